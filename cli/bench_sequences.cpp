// `mimic bench --sequences`: each depth video through a child `mimic sequence` (so frames/s and
// peak memory are the real program's, end to end), then A.glb scored against the ground truth
// frame by frame. Only the files a method may read go to the child; the truth and
// sequence.json's baselines are read here.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "mimic/io/gltf.hpp"
#include "mimic/eval/metrics.hpp"
#include "mimic/geometry/crossings.hpp"

namespace mimic::cli {

namespace {

namespace fs = std::filesystem;

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::vector<std::string> split_args(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Mean over vertices and interior frames of |x(t+1) - 2 x(t) + x(t-1)|: how much the motion
// shakes, in world units. 0 for fewer than 3 frames.
template <class At>
double jitter(int frames, int V, At at) {
  double sum = 0;
  for (int t = 1; t + 1 < frames; ++t) {
    const Points &a = at(t - 1), &b = at(t), &c = at(t + 1);
    for (int v = 0; v < V; ++v) sum += (c.row(v) - 2.0 * b.row(v) + a.row(v)).norm();
  }
  return frames < 3 ? 0.0 : sum / (static_cast<double>(frames - 2) * V);
}

// Two plots over time: the per-frame error on the moving vertices (mm) of mimic and of the two
// baselines; and how far the vertex that the performance moves most is from F, in the truth and
// in mimic (lag and jitter show there directly).
std::string error_plot_svg(const std::string& title, const std::vector<double>& mimic, const std::vector<double>& none,
                           const std::vector<double>& gap, const std::vector<int>& moving, double fps,
                           const std::vector<double>& vtruth, const std::vector<double>& vmimic, int vertex) {
  const double W = 1000, H = 650, x0 = 60, y0 = 40, w = W - x0 - 270, h = 250;
  const int n = static_cast<int>(mimic.size());
  double top = 1;
  for (int t = 0; t < n; ++t) top = std::max({top, mimic[t], none[t], std::min(gap[t], 3 * none[t])});
  top = std::ceil(top);
  auto X = [&](double t) { return x0 + w * t / std::max(1, n - 1); };
  auto Y = [&](double v) { return y0 + h * (1 - std::min(v, top) / top); };
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif' font-size='13'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n<text x='" << x0 << "' y='22' font-size='15'>" << title << "</text>\n";
  for (int t = 0; t < n; ++t)  // expressive frames shaded
    if (moving[t] >= 50) o << "<rect x='" << X(t - 0.5) << "' y='" << y0 << "' width='" << w / std::max(1, n - 1) << "' height='" << h << "' fill='#f2f2f2'/>\n";
  for (int k = 0; k <= top; ++k)
    o << "<line x1='" << x0 << "' x2='" << x0 + w << "' y1='" << Y(k) << "' y2='" << Y(k) << "' stroke='#ddd'/><text x='" << x0 - 8
      << "' y='" << Y(k) + 4 << "' text-anchor='end'>" << k << "</text>\n";
  const int step = std::max(1, static_cast<int>(std::round(fps)));
  for (int t = 0; t < n; t += step)
    o << "<text x='" << X(t) << "' y='" << y0 + h + 18 << "' text-anchor='middle'>" << fmt("%g", t / fps) << " s</text>\n";
  o << "<text x='18' y='" << y0 + h / 2 << "' transform='rotate(-90 18 " << y0 + h / 2
    << ")' text-anchor='middle'>mean error on moving vertices (mm)</text>\n";
  const std::vector<std::tuple<const std::vector<double>*, const char*, const char*>> lines{
      {&gap, "#9467bd", "identity gap (B's own face)"}, {&none, "#7f7f7f", "doing nothing (R = F)"}, {&mimic, "#1f77b4", "mimic"}};
  int row = 0;
  for (const auto& [v, colour, label] : lines) {
    o << "<polyline fill='none' stroke='" << colour << "' stroke-width='2' points='";
    for (int t = 0; t < n; ++t)
      if (moving[t] > 0) o << X(t) << ',' << Y((*v)[t]) << ' ';
    o << "'/>\n<line x1='" << x0 + w + 15 << "' x2='" << x0 + w + 40 << "' y1='" << y0 + 10 + 22 * row << "' y2='" << y0 + 10 + 22 * row
      << "' stroke='" << colour << "' stroke-width='3'/><text x='" << x0 + w + 46 << "' y='" << y0 + 14 + 22 * row << "'>" << label
      << "</text>\n";
    ++row;
  }
  o << "<text x='" << x0 + w + 15 << "' y='" << y0 + 14 + 22 * row << "' fill='#888'>grey: expressive frames</text>\n";
  // The second plot: one vertex's distance from F.
  const double y1 = y0 + h + 70;
  double vtop = 1;
  for (int t = 0; t < n; ++t) vtop = std::max({vtop, vtruth[t], vmimic[t]});
  vtop = std::ceil(vtop);
  auto Y1 = [&](double v) { return y1 + h * (1 - std::min(v, vtop) / vtop); };
  o << "<text x='" << x0 << "' y='" << y1 - 12 << "' font-size='15'>vertex " << vertex
    << ", the one the performance moves most: its distance from F (mm)</text>\n";
  const int vstep = std::max(1, static_cast<int>(vtop / 6));
  for (int k = 0; k <= vtop; k += vstep)
    o << "<line x1='" << x0 << "' x2='" << x0 + w << "' y1='" << Y1(k) << "' y2='" << Y1(k) << "' stroke='#ddd'/><text x='" << x0 - 8
      << "' y='" << Y1(k) + 4 << "' text-anchor='end'>" << k << "</text>\n";
  for (int t = 0; t < n; t += step)
    o << "<text x='" << X(t) << "' y='" << y1 + h + 18 << "' text-anchor='middle'>" << fmt("%g", t / fps) << " s</text>\n";
  row = 0;
  for (const auto& [v, colour, label] : std::vector<std::tuple<const std::vector<double>*, const char*, const char*>>{
           {&vtruth, "#2ca02c", "truth"}, {&vmimic, "#1f77b4", "mimic"}}) {
    o << "<polyline fill='none' stroke='" << colour << "' stroke-width='2' points='";
    for (int t = 0; t < n; ++t) o << X(t) << ',' << Y1((*v)[t]) << ' ';
    o << "'/>\n<line x1='" << x0 + w + 15 << "' x2='" << x0 + w + 40 << "' y1='" << y1 + 10 + 22 * row << "' y2='" << y1 + 10 + 22 * row
      << "' stroke='" << colour << "' stroke-width='3'/><text x='" << x0 + w + 46 << "' y='" << y1 + 14 + 22 * row << "'>" << label
      << "</text>\n";
    ++row;
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace

int bench_sequences(const Globals& g, const SequenceBench& opt) {
  const std::vector<std::string> dirs = find_folders(opt.dirs, {"sequence.json", "A_neutral.obj"}, "sequence");
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const fs::path work = opt.keep.empty() ? fs::temp_directory_path() / ("mimic-bench-seq-" + std::to_string(getpid()))
                                         : fs::path(opt.keep);
  fs::create_directories(work);
  const double mm = opt.unit_mm;
  const std::vector<std::string> variants = opt.variants.empty() ? std::vector<std::string>{""} : opt.variants;
  nlohmann::json rows = nlohmann::json::array();
  std::string md =
      "| sequence | depth | bases | variant | frames | expressive | transfer moving (mm) | do nothing | identity gap | "
      "ratio to lower baseline | below both baselines | jitter result / truth (mm) | frames with new self-x | "
      "frames/s | wall (s) | peak (MB) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  bool failed = false;
  std::vector<std::pair<std::string, std::string>> pictures;  // file, SVG

  RunProgress progress(g, static_cast<int>(dirs.size() * opt.bases.size() * variants.size()));
  for (const auto& dir : dirs) {
    const std::string name = fs::path(dir).filename().string();
    std::ifstream sj(dir + "/sequence.json");
    const nlohmann::json meta = nlohmann::json::parse(sj);
    const int N = meta.at("frames").get<int>();
    const double fps = meta.value("fps", 30.0);
    std::vector<Points> truth(N);
    char buf[64];
    for (int k = 0; k < N; ++k) {
      std::snprintf(buf, sizeof buf, "/groundtruth/A_expr_%04d.ply", k);
      truth[k] = read_points(dir + buf);
    }
    const Mesh F = read_mesh(dir + "/A_neutral.obj");
    const Points P0 = F.positions();
    const Triangles faces = F.faces();
    const OwnCrossings own(faces, self_intersecting_pairs(faces, P0));
    for (const auto& bases : opt.bases)
      for (const auto& variant : variants) {
        const int R = opt.repeat, total = N * R;
        const std::string stem = (work / (name + "-" + bases + "-" + std::to_string(&variant - &variants[0]))).string();
        std::string frames = dir + "/depth/" + opt.depth + "/frame_%04d.png";
        std::string base_frames = dir + "/landmarks/" + bases + "/frame_%04d.txt";
        if (R > 1) {  // list files playing the video R times over (`detect` ignores the bases')
          std::ofstream fl(stem + ".frames.txt"), bl(stem + ".bases.txt");
          for (int t = 0; t < total; ++t) {
            std::snprintf(buf, sizeof buf, "frame_%04d", t % N);
            fl << fs::absolute(dir + "/depth/" + opt.depth + "/" + buf + ".png").string() << "\n";
            bl << fs::absolute(dir + "/landmarks/" + bases + "/" + buf + ".txt").string() << "\n";
          }
          frames = stem + ".frames.txt", base_frames = stem + ".bases.txt";
        }
        std::vector<std::string> args{self, "-q"};
        if (g.threads > 0) args.insert(args.end(), {"--threads", std::to_string(g.threads)});
        // `detect`: no base-point file at all, A's found on F and every frame's in its depth.
        const bool detect = bases == "detect";
        args.insert(args.end(), {"sequence", "-r", dir + "/A_neutral.obj", "--camera", dir + "/camera.json", "--frames",
                                 frames, "--fps", fmt("%g", fps), "-o", stem});
        if (!detect) args.insert(args.end(), {"--base-ref", dir + "/A_landmarks.txt", "--base-target", base_frames});
        for (const auto& a : split_args(variant)) args.push_back(a);
        double wall_ms = 0, peak_mb = 0;
        progress.start(name + " " + bases + " base points" + (variant.empty() ? "" : ", " + variant));
        const int code = run_child(args, stem + ".log", wall_ms, peak_mb);
        progress.clear();
        nlohmann::json row = {{"sequence", name}, {"depth", opt.depth}, {"bases", bases}, {"variant", variant},
                              {"frames", total}, {"wall_ms", wall_ms}, {"peak_mb", peak_mb}};
        if (code != 0) {
          std::ifstream log(stem + ".log");
          std::string line, last;
          while (std::getline(log, line)) last = line;
          row["error"] = "exit " + std::to_string(code) + ": " + last;
          md += "| " + name + " | " + opt.depth + " | " + bases + " | " + variant + " | failed: " + row["error"].get<std::string>() +
                " |||||||||||\n";
          std::cerr << name << " " << bases << " " << variant << ": " << row["error"].get<std::string>() << "\n";
          rows.push_back(row);
          failed = true;
          continue;
        }
        const GlbAnimation anim = read_glb_animation(stem + "/A.glb");
        if (static_cast<int>(anim.frames.size()) != total || anim.base.rows() != P0.rows())
          input_error(stem + "/A.glb", "holds " + std::to_string(anim.frames.size()) + " frames, expected " + std::to_string(total));
        // Per frame: the error on the vertices the truth moves more than 1 mm, the baselines.
        std::vector<double> err(total, 0.0), dn(total, 0.0), ig(total, 0.0);
        std::vector<int> moving(total, 0), selfx(total, 0);
        double sum_err = 0, sum_dn = 0, sum_ig = 0;
        int expressive = 0, below = 0, selfx_frames = 0;
        for (int t = 0; t < total; ++t) {
          const Points& A = truth[t % N];
          const Points& Rt = anim.frames[t];
          double e = 0;
          int m = 0;
          for (long v = 0; v < A.rows(); ++v)
            if ((A.row(v) - P0.row(v)).norm() * mm > 1.0) e += (Rt.row(v) - A.row(v)).norm(), ++m;
          moving[t] = m;
          err[t] = m ? e / m * mm : 0.0;
          const auto& b = meta["per_frame"][t % N]["baselines_mm"];
          dn[t] = b.value("do_nothing_active", 0.0);
          ig[t] = b["identity_gap_active"].is_number() ? b["identity_gap_active"].get<double>() : 0.0;
          for (const auto& pr : self_intersecting_pairs(faces, Rt))
            if (!own.allows(pr)) ++selfx[t];
          selfx_frames += selfx[t] > 0;
          if (m >= 50) {
            ++expressive;
            sum_err += err[t], sum_dn += dn[t], sum_ig += ig[t];
            below += err[t] < std::min(dn[t], ig[t]);
          }
        }
        const int V = static_cast<int>(P0.rows());
        int vmax = 0;  // the vertex the truth moves most, over the whole video
        double far = -1;
        for (int t = 0; t < N; ++t)
          for (int v = 0; v < V; ++v)
            if (const double d = (truth[t].row(v) - P0.row(v)).norm(); d > far) far = d, vmax = v;
        std::vector<double> vtruth(total), vmimic(total);
        for (int t = 0; t < total; ++t) {
          vtruth[t] = (truth[t % N].row(vmax) - P0.row(vmax)).norm() * mm;
          vmimic[t] = (anim.frames[t].row(vmax) - P0.row(vmax)).norm() * mm;
        }
        const double jr = jitter(total, V, [&](int t) -> const Points& { return anim.frames[t]; }) * mm;
        const double jt = jitter(total, V, [&](int t) -> const Points& { return truth[t % N]; }) * mm;
        const double n = std::max(expressive, 1);
        const double lower = std::min(sum_dn, sum_ig) / n;
        std::ifstream rep(stem + "/sequence.json");
        const nlohmann::json report = nlohmann::json::parse(rep);
        row.update({{"expressive_frames", expressive},
                    {"transfer_moving_mm", sum_err / n},
                    {"do_nothing_mm", sum_dn / n},
                    {"identity_gap_mm", sum_ig / n},
                    {"ratio_to_lower_baseline", sum_err / n / lower},
                    {"below_both_fraction", below / n},
                    {"jitter_mm", jr},
                    {"jitter_truth_mm", jt},
                    {"frames_with_new_self_intersections", selfx_frames},
                    {"frames_per_second", 1000.0 * total / wall_ms},
                    {"child_totals", report["totals"]},
                    {"per_frame", {{"transfer_moving_mm", err}, {"do_nothing_mm", dn}, {"identity_gap_mm", ig},
                                   {"moving_vertices", moving}, {"new_self_intersections", selfx}}}});
        md += "| " + name + " | " + opt.depth + " | " + bases + " | " + (variant.empty() ? "defaults" : "`" + variant + "`") +
              " | " + std::to_string(total) + " | " + std::to_string(expressive) + " | " + fmt("%.2f", sum_err / n) + " | " +
              fmt("%.2f", sum_dn / n) + " | " + fmt("%.2f", sum_ig / n) + " | " + fmt("%.2f", sum_err / n / lower) + " | " +
              fmt("%.0f%%", 100.0 * below / n) + " | " + fmt("%.3f", jr) + " / " + fmt("%.3f", jt) + " | " +
              std::to_string(selfx_frames) + " | " + fmt("%.1f", 1000.0 * total / wall_ms) + " | " +
              fmt("%.1f", wall_ms / 1000) + " | " + fmt("%.0f", peak_mb) + " |\n";
        if (!g.quiet)
          std::cerr << name << " " << opt.depth << " depth, " << bases << " base points" << (variant.empty() ? "" : ", " + variant)
                    << ": moving " << fmt("%.2f", sum_err / n) << " mm (lower baseline " << fmt("%.2f", lower) << "), below both "
                    << fmt("%.0f%%", 100.0 * below / n) << ", jitter " << fmt("%.3f", jr) << " / " << fmt("%.3f", jt)
                    << " mm, " << fmt("%.1f", 1000.0 * total / wall_ms) << " frames/s, " << fmt("%.0f", peak_mb) << " MB"
                    << std::endl;
        rows.push_back(row);
        pictures.emplace_back(opt.out + "-" + name + "-" + bases + (variants.size() > 1 ? "-" + std::to_string(&variant - &variants[0]) : "") + ".svg",
                              error_plot_svg(name + ", " + opt.depth + " depth, " + bases + " base points" +
                                                 (variant.empty() ? "" : ", " + variant),
                                             err, dn, ig, moving, fps, vtruth, vmimic, vmax));
      }
  }
  if (opt.keep.empty()) fs::remove_all(work);
  md += "\nExpressive frames: at least 50 vertices that the truth moves more than 1 mm from A's neutral; the errors and "
        "baselines are means over them, on those moving vertices. Jitter: the mean over all vertices and frames of "
        "|x(t+1) - 2x(t) + x(t-1)|. Frames/s: the whole `mimic sequence` process, loading and the neutral fit included.\n";
  OutputBatch batch;
  batch.text(opt.out + ".md", md);
  batch.text(opt.out + ".json", nlohmann::json({{"rows", rows}}).dump(1) + "\n");
  for (const auto& [file, svg] : pictures) batch.text(file, svg);
  batch.commit();
  progress.finish();
  if (!g.quiet) std::cerr << "wrote " << opt.out << ".md and " << opt.out << ".json\n";
  std::cout << md;
  return failed ? 1 : 0;
}

}  // namespace mimic::cli
