// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
#include "mimic/geometry/base_points.hpp"

#include <fnmatch.h>

#include <cstdlib>
#include <sstream>

#include <cmath>

#include "mimic/core/error.hpp"

namespace mimic {

bool BasePoints::usable(int l) const {
  return l >= 0 && l < size() && target.row(l).allFinite() && ref_anchor.row(l).allFinite();
}

std::vector<int> BasePoints::usable_ids() const {
  std::vector<int> ids;
  for (int l = 0; l < size(); ++l)
    if (usable(l)) ids.push_back(l);
  return ids;
}

std::vector<int> BasePoints::select(const std::string& spec) const {
  if (spec == "all") return usable_ids();
  std::vector<char> chosen(size(), 0);
  std::stringstream ss(spec);
  for (std::string tok; std::getline(ss, tok, ',');) {
    if (tok.empty()) continue;
    char* end = nullptr;
    const long id = std::strtol(tok.c_str(), &end, 10);
    if (*end == '\0') {
      if (id >= 0 && id < size()) chosen[id] = 1;
      continue;
    }
    for (int l = 0; l < size(); ++l)
      if (l < static_cast<int>(names.size()) && fnmatch(tok.c_str(), names[l].c_str(), 0) == 0) chosen[l] = 1;
  }
  std::vector<int> ids;
  for (int l : usable_ids())
    if (chosen[l]) ids.push_back(l);
  return ids;
}

Vec3 BasePoints::ref_position(const Mesh& R, int l) const {
  return ref_vertex[l] >= 0 ? R.position(ref_vertex[l]) : Vec3(ref_anchor.row(l).transpose());
}

void BasePoints::validate(const std::string& ref_file, const std::string& target_file,
                          std::vector<std::string>* warnings) const {
  if (target.rows() != size())
    throw InputError(ref_file + " and " + target_file + ": base point counts differ (" +
                     std::to_string(size()) + " on the reference, " +
                     std::to_string(target.rows()) + " on the target); they are matched by order");
  const auto ids = usable_ids();
  if (warnings)
    for (int l = 0; l < size(); ++l)
      if (!usable(l))
        warnings->push_back(target_file + ": base point " + std::to_string(l) +
                            (names.size() > size_t(l) && !names[l].empty() ? " (" + names[l] + ")" : "") +
                            " is missing; skipped");
  if (ids.size() < 3)
    throw InputError(target_file + ": only " + std::to_string(ids.size()) +
                     " usable base points; at least 3 non-collinear ones are needed");
  // Non-collinear on both sides: some triple must span a triangle of real area.
  auto spans = [&](const Points& P) {
    const Vec3 a = P.row(ids[0]).transpose();
    Vec3 b = a;
    double far = 0;
    for (int l : ids)
      if ((P.row(l).transpose() - a).norm() > far) far = (P.row(l).transpose() - a).norm(), b = P.row(l).transpose();
    if (far <= 0) return false;
    for (int l : ids) {
      const Vec3 c = P.row(l).transpose();
      if ((b - a).cross(c - a).norm() > 1e-6 * far * far) return true;
    }
    return false;
  };
  // Two base points on one vertex of F is a mistake in the file. Two at one place on the target
  // is not: a depth camera's quantised depth and a detector's nearest valid pixel do it (12 times
  // in the shared video's landmark files).
  for (size_t a = 0; a < ids.size(); ++a)
    for (size_t b = a + 1; b < ids.size(); ++b)
      if (ref_anchor.row(ids[a]) == ref_anchor.row(ids[b]))
        input_error(ref_file, "base points " + std::to_string(ids[a]) + " and " + std::to_string(ids[b]) +
                                  " are at the same place on the reference" +
                                  (ref_vertex[ids[a]] >= 0 ? " (vertex " + std::to_string(ref_vertex[ids[a]]) + ")" : ""));
  auto all_at_one = [&](const Points& P) {
    for (int l : ids)
      if (P.row(l) != P.row(ids[0])) return false;
    return true;
  };
  if (all_at_one(target)) input_error(target_file, "the usable base points all coincide");
  if (!spans(target)) input_error(target_file, "the usable base points are collinear");
  if (!spans(ref_anchor)) input_error(ref_file, "the usable base points are collinear");
}

namespace {
// The RMS distance of P's rows `ids` from their centroid.
double spread(const Points& P, const std::vector<int>& ids) {
  Vec3 c = Vec3::Zero();
  for (int l : ids) c += P.row(l).transpose();
  c /= static_cast<double>(ids.size());
  double s = 0;
  for (int l : ids) s += (P.row(l).transpose() - c).squaredNorm();
  return std::sqrt(s / static_cast<double>(ids.size()));
}
}  // namespace

double BasePoints::spread_ratio() const {
  const auto ids = usable_ids();
  return spread(target, ids) / spread(ref_anchor, ids);
}

double BasePoints::ref_spread() const {
  std::vector<int> ids;
  for (int l = 0; l < size(); ++l)
    if (ref_anchor.row(l).allFinite()) ids.push_back(l);
  return ids.empty() ? 0.0 : spread(ref_anchor, ids);
}

void BasePoints::check_scale(const std::string& ref_file, const std::string& target_file) const {
  // Two faces differ in size by a few tens of percent; a factor of 3 is a unit, not a face.
  const double r = spread_ratio();
  if (r <= 3.0 && r >= 1.0 / 3.0) return;
  const double big = r > 1 ? r : 1 / r;
  std::ostringstream ratio;
  ratio.precision(3);
  ratio << big;
  const std::string units =
      std::abs(big / 1000 - 1) < 0.2 ? " (millimetres against metres?)"
      : std::abs(big / 100 - 1) < 0.2 ? " (centimetres against metres?)"
      : std::abs(big / 25.4 - 1) < 0.2 ? " (millimetres against inches?)"
                                       : "";
  input_error(target_file, "the base points spread " + ratio.str() + " times " + (r > 1 ? "wider" : "narrower") +
                               " than on the reference " + ref_file + units +
                               ": the two are in different units. Convert one, or give --align similarity "
                               "to fit the scale");
}

}  // namespace mimic
