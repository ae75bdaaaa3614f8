#include "svg.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "mimic/fit/job.hpp"

namespace mimic {

namespace {

struct Frame {  // world xy -> SVG pixels, equal scale on both axes
  double x0, y1, s, pad;
  double x(double wx) const { return pad + (wx - x0) * s; }
  double y(double wy) const { return pad + (y1 - wy) * s; }
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string num_g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

std::string iteration_svg(const IterationReport& rep, int K, const Mesh& F, const Mesh& R, const Target& T,
                          const BasePoints& base, const std::vector<Pair>& pairs, const std::vector<int>& status) {
  const Points PF = F.rest_positions(), PR = R.positions();
  Eigen::RowVector3d lo = PF.colwise().minCoeff().cwiseMin(PR.colwise().minCoeff()).cwiseMin(T.points.colwise().minCoeff());
  Eigen::RowVector3d hi = PF.colwise().maxCoeff().cwiseMax(PR.colwise().maxCoeff()).cwiseMax(T.points.colwise().maxCoeff());
  const double size = 720, pad = 40;
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const Frame fr{lo.x(), hi.y(), (size - 2 * pad) / (span > 0 ? span : 1.0), pad};
  const double W = fr.x(hi.x()) + pad, H = fr.y(lo.y()) + pad + 40;

  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << num(W) << "' height='" << num(H) << "' viewBox='0 0 "
    << num(W) << ' ' << num(H) << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  // A band (every vertex on the border, as the circle example is) projects onto its outline:
  // draw the border only, so the curve reads as a curve.
  bool band = true;
  for (auto vh : F.openmesh().vertices()) band = band && vh.is_boundary();
  auto edges = [&](const Mesh& m, const Points& P, const char* style) {
    s << "<g " << style << " fill='none'>";
    for (auto eh : m.openmesh().edges()) {
      if (band && !eh.is_boundary()) continue;
      const int a = eh.v0().idx(), b = eh.v1().idx();
      s << "<line x1='" << num(fr.x(P(a, 0))) << "' y1='" << num(fr.y(P(a, 1))) << "' x2='" << num(fr.x(P(b, 0)))
        << "' y2='" << num(fr.y(P(b, 1))) << "'/>";
    }
    s << "</g>\n";
  };
  edges(F, PF, "stroke='#c8c8c8' stroke-width='1' stroke-dasharray='4 3'");
  s << "<g stroke='#2ca02c' stroke-width='1.2'>";
  for (size_t i = 0; i < pairs.size(); ++i)
    if (status[i] == kKept) {
      const Vec3 p = PR.row(pairs[i].vertex).transpose(), q = T.points.row(pairs[i].target).transpose();
      s << "<line x1='" << num(fr.x(p.x())) << "' y1='" << num(fr.y(p.y())) << "' x2='" << num(fr.x(q.x()))
        << "' y2='" << num(fr.y(q.y())) << "'/>";
    }
  s << "</g>\n";
  edges(R, PR, "stroke='#1f5fbf' stroke-width='2'");

  std::vector<char> unmatched(T.size(), 0);
  for (int j : rep.unmatched) unmatched[j] = 1;
  const bool labels = T.size() <= 200;
  for (int j = 0; j < T.size(); ++j) {
    const double x = fr.x(T.points(j, 0)), y = fr.y(T.points(j, 1));
    s << "<circle cx='" << num(x) << "' cy='" << num(y) << "' r='4' fill='" << (unmatched[j] ? "white" : "#d62728")
      << "' stroke='#d62728' stroke-width='1.5'/>";
    if (labels) s << "<text x='" << num(x + 6) << "' y='" << num(y - 6) << "' font-size='11' fill='#7f1d1d'>" << j << "</text>";
  }
  s << '\n';
  for (int l : base.usable_ids()) {
    const Vec3 r = base.target.row(l).transpose(), rp = base.ref_position(R, l);
    const double x = fr.x(r.x()), y = fr.y(r.y());
    s << "<polygon points='" << num(x) << ',' << num(y - 8) << ' ' << num(x - 7) << ',' << num(y + 5) << ' '
      << num(x + 7) << ',' << num(y + 5) << "' fill='#ff7f0e' stroke='#8a4500'/>";
    s << "<circle cx='" << num(fr.x(rp.x())) << "' cy='" << num(fr.y(rp.y())) << "' r='9' fill='none' stroke='#7b2cbf' stroke-width='2'/>";
  }
  s << "\n<text x='" << num(pad) << "' y='" << num(H - 34) << "' font-size='16'>iteration " << rep.k << '/' << K
    << " · kept " << rep.pairs_kept << " of " << rep.pairs_found << " pairs · RMS to target " << num_g(rep.rms)
    << "</text>\n<text x='" << num(pad) << "' y='" << num(H - 12) << "' font-size='13' fill='#444'>no correspondence: "
    << (rep.unmatched.size() <= 60 ? format_ranges(rep.unmatched) : std::to_string(rep.unmatched.size()) + " points")
    << " · open dots; dashed: F; blue: R; green: kept pairs</text>\n</svg>\n";
  return s.str();
}

namespace {

// 0 -> pale blue-grey, 0.5 -> warm yellow, 1 -> deep red: small errors recede, large ones shout.
Vec3 ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const Vec3 a(0.80, 0.84, 0.90), b(0.99, 0.80, 0.30), c(0.70, 0.05, 0.10);
  return t < 0.5 ? Vec3(a + (b - a) * (2 * t)) : Vec3(b + (c - b) * (2 * t - 1));
}

std::string rgb(const Vec3& c) {
  char b[16];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", int(255 * std::clamp(c.x(), 0.0, 1.0)),
                int(255 * std::clamp(c.y(), 0.0, 1.0)), int(255 * std::clamp(c.z(), 0.0, 1.0)));
  return b;
}

}  // namespace

std::string error_panels_svg(const Triangles& faces, const std::vector<Points>& shapes,
                             const std::vector<Eigen::VectorXd>& values, const std::vector<std::string>& titles,
                             double vmax, const std::string& unit) {
  Eigen::RowVector3d lo = shapes.front().colwise().minCoeff(), hi = shapes.front().colwise().maxCoeff();
  for (const Points& P : shapes) lo = lo.cwiseMin(P.colwise().minCoeff()), hi = hi.cwiseMax(P.colwise().maxCoeff());
  const double panel = 420, pad = 20, top = 36;
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double sc = (panel - 2 * pad) / (span > 0 ? span : 1.0);
  const double ph = (hi.y() - lo.y()) * sc + 2 * pad;
  const double W = panel * shapes.size(), H = top + ph + 56;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << num(W) << "' height='" << num(H) << "' viewBox='0 0 "
    << num(W) << ' ' << num(H) << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  const Vec3 light = Vec3(0.3, 0.4, 1.0).normalized();
  for (size_t k = 0; k < shapes.size(); ++k) {
    const Points& P = shapes[k];
    const double ox = k * panel + pad - lo.x() * sc, oy = top + pad + hi.y() * sc;
    s << "<text x='" << num(k * panel + panel / 2) << "' y='24' font-size='16' text-anchor='middle'>" << titles[k]
      << "</text>\n<g stroke-width='0.3' stroke-linejoin='round'>";
    // Painter's order, far to near; triangles facing away are hidden by the near ones anyway.
    std::vector<std::pair<double, int>> order;
    for (int f = 0; f < faces.rows(); ++f) {
      const Vec3 a = P.row(faces(f, 0)), b = P.row(faces(f, 1)), c = P.row(faces(f, 2));
      if ((b - a).cross(c - a).z() > 0) order.emplace_back(a.z() + b.z() + c.z(), f);
    }
    std::sort(order.begin(), order.end());
    for (const auto& [depth, f] : order) {
      const Vec3 a = P.row(faces(f, 0)), b = P.row(faces(f, 1)), c = P.row(faces(f, 2));
      const double shade = 0.45 + 0.55 * std::max(0.0, (b - a).cross(c - a).normalized().dot(light));
      const double v = (values[k][faces(f, 0)] + values[k][faces(f, 1)] + values[k][faces(f, 2)]) / 3;
      const std::string col = rgb(shade * ramp(v / vmax));
      s << "<polygon fill='" << col << "' stroke='" << col << "' points='";
      for (const Vec3& q : {a, b, c}) s << num(ox + q.x() * sc) << ',' << num(oy - q.y() * sc) << ' ';
      s << "'/>";
    }
    s << "</g>\n";
  }
  // The colour scale.
  const double bx = W / 2 - 150, by = H - 40;
  for (int i = 0; i < 60; ++i)
    s << "<rect x='" << num(bx + 5 * i) << "' y='" << num(by) << "' width='5.5' height='12' fill='" << rgb(ramp(i / 59.0))
      << "'/>";
  s << "<text x='" << num(bx - 8) << "' y='" << num(by + 11) << "' font-size='13' text-anchor='end'>0</text>"
    << "<text x='" << num(bx + 308) << "' y='" << num(by + 11) << "' font-size='13'>" << num_g(vmax) << ' ' << unit
    << " and more</text>\n</svg>\n";
  return s.str();
}

}  // namespace mimic
