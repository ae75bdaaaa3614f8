// `mimic bench --detect`: the detected base points against the case's own, per point name.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "commands.hpp"
#include "mimic/strategy/detector.hpp"

namespace mimic::cli {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
std::string mm2(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return std::isfinite(x) ? b : "–";
}
}  // namespace

void PointAccuracy::add(const std::string& side, const std::string& view, const Points& found, const Points& truth,
                        double unit_mm) {
  View v{side, view, std::vector<double>(found.rows(), NAN)};
  for (int l = 0; l < found.rows() && l < truth.rows(); ++l)
    if (found.row(l).allFinite() && truth.row(l).allFinite()) v.mm[l] = (found.row(l) - truth.row(l)).norm() * unit_mm;
  views_.push_back(std::move(v));
}

nlohmann::json PointAccuracy::json() const {
  nlohmann::json j = nlohmann::json::object();
  const auto& names = base_point_names();
  for (const char* side : {"A", "B"}) {
    nlohmann::json per_name = nlohmann::json::object(), views = nlohmann::json::object();
    std::vector<double> all;
    for (int l = 0; l < kBasePointCount; ++l) {
      std::vector<double> d;
      for (const View& v : views_)
        if (v.side == side && l < static_cast<int>(v.mm.size()) && std::isfinite(v.mm[l])) d.push_back(v.mm[l]);
      if (d.empty()) continue;
      all.insert(all.end(), d.begin(), d.end());
      per_name[names[l]] = {{"median_mm", median(d)}, {"mean_mm", std::accumulate(d.begin(), d.end(), 0.0) / d.size()},
                            {"max_mm", *std::max_element(d.begin(), d.end())}, {"views", d.size()}};
    }
    for (const View& v : views_) {
      if (v.side != side) continue;
      std::vector<double> d;
      for (double x : v.mm)
        if (std::isfinite(x)) d.push_back(x);
      views[v.name] = {{"median_mm", median(d)}, {"points", d.size()}};
    }
    if (!all.empty()) j[side] = {{"median_mm", median(all)}, {"per_point", per_name}, {"per_view", views}};
  }
  return j;
}

std::string PointAccuracy::markdown() const {
  const nlohmann::json j = json();
  std::string md;
  for (const char* side : {"A", "B"}) {
    if (!j.contains(side)) continue;
    const auto& s = j[side];
    md += std::string("\n**Detected base points on ") + (side[0] == 'A' ? "A (the mesh)" : "B (the depth)") +
          "** against the case's own: median " + mm2(s["median_mm"]) + " mm over all points of " +
          std::to_string(s["per_view"].size()) + " views\n\n| point | median (mm) | mean (mm) | worst (mm) | views |\n|---|---|---|---|---|\n";
    for (const char* name : base_point_names())
      if (s["per_point"].contains(name)) {
        const auto& p = s["per_point"][name];
        md += std::string("| ") + name + " | " + mm2(p["median_mm"]) + " | " + mm2(p["mean_mm"]) + " | " + mm2(p["max_mm"]) +
              " | " + std::to_string(p["views"].get<int>()) + " |\n";
      }
  }
  return md;
}

}  // namespace mimic::cli
