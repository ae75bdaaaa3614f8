// `mimic view`: one self-contained HTML page that shows a result in 3D beside F and the truth,
// coloured by the error or the displacement, and plays a sequence (viewer/src/main.js draws it).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "mimic/core/error.hpp"
#include "mimic/io/gltf.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/video/sequence.hpp"

#ifdef MIMIC_HAVE_VIEWER
extern const char* const kViewerPage;  // viewer/page.html with the bundled script (viewer_page.cpp)
#else
static const char* const kViewerPage = nullptr;
#endif

namespace mimic::cli {

namespace {

namespace fs = std::filesystem;

std::string base64(const void* data, size_t n) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve(4 * ((n + 2) / 3));
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t v = (uint32_t(p[i]) << 16) | (i + 1 < n ? uint32_t(p[i + 1]) << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < n ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < n ? abc[v & 63] : '=';
  }
  return out;
}

template <class T>
std::string base64(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

// Frames as int16 offsets from F, one scale for all: 2 bytes a coordinate instead of 4 keeps a
// 90-frame page with its truth near 14 MB; at 30 mm of largest offset a step is 1 micrometre.
nlohmann::json offsets(const Points& F, const std::vector<Points>& frames) {
  double far = 0;
  for (const Points& P : frames) far = std::max(far, (P - F).cwiseAbs().maxCoeff());
  const double scale = far > 0 ? far / 32767.0 : 1.0;
  std::vector<int16_t> q;
  q.reserve(frames.size() * F.size());
  for (const Points& P : frames)
    for (long i = 0; i < P.size(); ++i) q.push_back(static_cast<int16_t>(std::lround((P.data()[i] - F.data()[i]) / scale)));
  return {{"scale", scale}, {"offsets", base64(q)}};
}

void check_rows(const Points& P, long rows, const std::string& path, const std::string& of) {
  if (P.rows() != rows)
    input_error(path, "has " + std::to_string(P.rows()) + " vertices, but " + of + " has " + std::to_string(rows));
}

// F for a still result R that `mimic transfer` wrote: R.report.json beside it names F as the
// transfer was given it, as is or relative to the report's folder.
std::string reference_from_report(const std::string& result) {
  const std::string ext = extension(result);  // R.obj -> R.report.json, as add_outputs names it
  const std::string report = result.substr(0, result.size() - ext.size()) + ".report.json";
  const std::string none = "a still result needs --reference F";
  if (!fs::exists(report))
    input_error(result, none + " (no " + fs::path(report).filename().string() + " beside it names F)");
  std::ifstream in(report);
  const nlohmann::json rep = nlohmann::json::parse(in, nullptr, false);
  const nlohmann::json* ref = nullptr;
  if (!rep.is_discarded() && rep.is_object() && rep.contains("inputs") && rep["inputs"].is_object() &&
      rep["inputs"].contains("reference") && rep["inputs"]["reference"].is_string())
    ref = &rep["inputs"]["reference"];
  if (!ref) input_error(report, "is not a mimic report (no inputs.reference): " + none);
  const fs::path named = ref->get<std::string>();
  for (const fs::path& p : {named, fs::path(report).parent_path() / named})
    if (!named.empty() && fs::is_regular_file(p)) return p.string();
  input_error(report, "names F as " + named.string() + ", which is not there: " + none);
}

}  // namespace

Command add_view(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("view", "write one HTML page showing a result or a sequence in 3D (no network needed)");
  struct State {
    std::string input, reference, truth, points, report, out, title;
    double fps = 0, unit_mm = 1000.0;
  };
  auto st = std::make_shared<State>();
  cmd->add_option("input", st->input, "a result mesh (R.obj), a `mimic sequence` output folder, or its A.glb")->required();
  cmd->add_option("--reference,-r", st->reference,
                  "F, A's neutral mesh (default: for R.obj, the F its R.report.json names; a sequence's A.glb holds it)");
  cmd->add_option("--truth", st->truth,
                  "the ground truth: a mesh for a still; for a sequence, one file per frame (a pattern with %0Nd, "
                  "a folder or a list, as `mimic sequence --frames` takes)");
  cmd->add_option("--points", st->points, "target points to show on the result (F's frame, or the camera's with --report)");
  cmd->add_option("--report", st->report, "R.report.json: its alignment brings --points from the camera into F's frame");
  cmd->add_option("--fps", st->fps, "play a sequence at this rate (default: the glb's)")->check(CLI::PositiveNumber);
  cmd->add_option("--title", st->title, "the page's title (default: the input's name)");
  cmd->add_option("--unit-mm", st->unit_mm, "millimetres per world unit")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("-o,--out", st->out, "the HTML page to write")->required();
  return {cmd, [&g, st] {
    if (!kViewerPage)
      throw InputError("view: this mimic was built without the viewer page (run scripts/deps.sh, which installs "
                       "three.js with npm, then build again)");
    if (!st->report.empty() && st->points.empty()) throw InputError("view: --report only places --points; give --points too");
    // The frames: a still's one result, or a sequence's frames from its glb.
    Points F;
    Triangles faces;
    std::vector<Points> results;
    double fps = 0;
    std::string glb = fs::is_directory(st->input) ? (fs::path(st->input) / "A.glb").string() : st->input;
    const bool sequence = extension(glb) == ".glb";
    if (sequence) {
      if (!fs::exists(glb)) input_error(glb, "missing (a `mimic sequence` output folder holds A.glb)");
      GlbAnimation a = read_glb_animation(glb);
      if (a.frames.empty()) input_error(glb, "holds no frames");
      F = a.base, faces = a.faces, results = std::move(a.frames), fps = a.fps;
      if (!st->reference.empty()) check_rows(read_mesh(st->reference).positions(), F.rows(), st->reference, glb);
    } else {
      if (!fs::exists(st->input)) input_error(st->input, "missing");
      if (st->reference.empty()) st->reference = reference_from_report(st->input);
      const Mesh Fm = read_mesh(st->reference);
      const Mesh R = read_mesh(st->input);
      check_same_topology(Fm, st->reference, R, st->input);
      F = Fm.positions(), faces = Fm.faces(), results = {R.positions()};
    }
    if (st->fps > 0) fps = st->fps;
    std::vector<Points> truth;
    if (!st->truth.empty()) {
      const std::vector<std::string> files = sequence ? list_frames(st->truth, extension(st->truth)) : std::vector{st->truth};
      if (sequence && files.size() != results.size())
        input_error(st->truth, "names " + std::to_string(files.size()) + " frames, but " + glb + " holds " +
                                   std::to_string(results.size()));
      for (const std::string& f : files) truth.push_back(read_points(f)), check_rows(truth.back(), F.rows(), f, "F");
    }
    nlohmann::json d;
    d["unit_mm"] = st->unit_mm;
    d["fps"] = sequence ? fps : 0.0;
    std::vector<float> ref(F.data(), F.data() + F.size());
    d["reference"] = base64(ref);
    std::vector<uint32_t> tri(faces.data(), faces.data() + faces.size());
    d["faces"] = base64(tri);
    d["results"] = offsets(F, results);
    d["truth"] = truth.empty() ? nlohmann::json() : offsets(F, truth);
    d["result_title"] = sequence ? "mimic" : fs::path(st->input).filename().string();
    if (!st->points.empty()) {
      Points T = read_points(st->points);
      if (!st->report.empty()) {
        std::ifstream in(st->report);
        if (!in) input_error(st->report, "cannot open");
        const nlohmann::json rep = nlohmann::json::parse(in, nullptr, false);
        if (rep.is_discarded() || !rep.contains("alignment")) input_error(st->report, "is not a mimic report (no alignment)");
        const auto& a = rep.at("alignment");
        Eigen::Matrix3d Rm;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) Rm(i, j) = a.at("rotation")[i][j].get<double>();
        const double s = a.at("scale").get<double>();
        const Vec3 t(a.at("translation")[0].get<double>(), a.at("translation")[1].get<double>(), a.at("translation")[2].get<double>());
        for (long j = 0; j < T.rows(); ++j) T.row(j) = (s * Rm * T.row(j).transpose() + t).transpose();
      }
      std::vector<float> p(T.data(), T.data() + T.size());
      d["points"] = base64(p);
    }
    std::string json = d.dump();
    for (size_t at = 0; (at = json.find("</", at)) != std::string::npos; at += 3) json.replace(at, 2, "<\\/");
    std::string page = kViewerPage;
    const std::string title = st->title.empty() ? fs::path(st->input).filename().string() : st->title;
    std::string safe;
    for (char c : title) safe += c == '<' ? std::string("&lt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
    for (size_t at; (at = page.find("@TITLE@")) != std::string::npos;) page.replace(at, 7, safe);
    page.replace(page.find("@DATA@"), 6, json);
    OutputBatch batch;
    batch.text(st->out, page);
    batch.commit();
    if (!g.quiet)
      std::cout << "wrote " << st->out << " (" << results.size() << (results.size() == 1 ? " shape" : " frames")
                << (truth.empty() ? "" : ", with the truth") << ", " << page.size() / 1000000.0 << " MB)\n";
    return 0;
  }};
}

}  // namespace mimic::cli
