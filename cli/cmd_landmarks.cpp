// `mimic landmarks`: A's 32 base points found on the mesh (rendered, detected, put back on its
// surface), written as a base-point file, with a picture of them for a person to check.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <sstream>

#include "commands.hpp"
#include "mimic/fit/landmarks.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "svg.hpp"

namespace mimic::cli {

namespace {

// A grey image as PNG bytes: stored (uncompressed) deflate blocks, enough for a picture's
// background that librsvg reads once.
std::string grey_png(const GreyImage& img) {
  auto crc = [](const std::string& s) {
    static uint32_t table[256];
    static bool made = false;
    if (!made) {
      for (uint32_t n = 0; n < 256; ++n) {
        uint32_t c = n;
        for (int k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
        table[n] = c;
      }
      made = true;
    }
    uint32_t c = 0xffffffffu;
    for (unsigned char b : s) c = table[(c ^ b) & 0xff] ^ (c >> 8);
    return c ^ 0xffffffffu;
  };
  auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(static_cast<uint32_t>(data.size())) + type + data + be32(crc(type + data));
  };
  std::string raw;
  for (int v = 0; v < img.height; ++v) {
    raw += '\0';  // filter: none
    raw.append(reinterpret_cast<const char*>(&img.pixels[static_cast<size_t>(v) * img.width]), img.width);
  }
  std::string z = "\x78\x01";
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  for (size_t at = 0; at < raw.size() || at == 0; at += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - at);
    z += char(at + n >= raw.size() ? 1 : 0);
    z += char(n & 0xff), z += char(n >> 8), z += char(~n & 0xff), z += char((~n >> 8) & 0xff);
    z.append(raw, at, n);
    if (raw.empty()) break;
  }
  z += be32((b << 16) | a);
  const std::string ihdr = be32(img.width) + be32(img.height) + std::string{8, 0, 0, 0, 0};
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", z) + chunk("IEND", "");
}

std::string base64(const std::string& s) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < s.size(); i += 3) {
    const uint32_t v = uint8_t(s[i]) << 16 | uint8_t(s[i + 1]) << 8 | uint8_t(s[i + 2]);
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += k[v & 63];
  }
  if (i + 1 == s.size()) {
    const uint32_t v = uint8_t(s[i]) << 16;
    out += k[v >> 18], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == s.size()) {
    const uint32_t v = uint8_t(s[i]) << 16 | uint8_t(s[i + 1]) << 8;
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
  return out;
}

// The render with the points drawn and named: each part of the face (eyes, nose, lips) in its
// colour, the labels pushed out from the part's centre with a thin leader line.
std::string landmarks_svg(const MeshLandmarks& m, const std::string& title) {
  const GreyImage& img = m.render.image;
  const double k = 2.0;  // the picture is the render at twice its size
  const double W = img.width * k, H = img.height * k;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' xmlns:xlink='http://www.w3.org/1999/xlink' width='" << W
    << "' height='" << H << "' viewBox='0 0 " << W << " " << H << "'>\n"
    << "<rect width='100%' height='100%' fill='black'/>\n"
    << "<image x='0' y='0' width='" << W << "' height='" << H
    << "' preserveAspectRatio='none' xlink:href='data:image/png;base64," << base64(grey_png(img)) << "'/>\n";
  const auto& names = base_point_names();
  const char* colour[3] = {"#2ec4ff", "#ffb000", "#ff4d8d"};
  auto part_of = [&](int l) { return l < 12 ? 0 : l < 20 ? 1 : 2; };
  // Part centres (the eyes apart).
  Eigen::MatrixX2d centre = Eigen::MatrixX2d::Zero(4, 2);
  Eigen::Vector4d n = Eigen::Vector4d::Zero();
  auto group = [](int l) { return l < 6 ? 0 : l < 12 ? 1 : l < 20 ? 2 : 3; };
  for (int l = 0; l < kBasePointCount; ++l)
    if (m.vertex[l] >= 0) centre.row(group(l)) += m.pixels.row(l) * k, n[group(l)] += 1;
  for (int g = 0; g < 4; ++g)
    if (n[g] > 0) centre.row(g) /= n[g];
  s << "<g font-family='sans-serif' font-size='11' stroke-linejoin='round'>\n";
  for (int l = 0; l < kBasePointCount; ++l) {
    if (m.vertex[l] < 0) continue;
    const Eigen::RowVector2d p = m.pixels.row(l) * k;
    Eigen::RowVector2d dir = p - centre.row(group(l));
    if (dir.norm() < 1e-6) dir << 0, -1;
    dir.normalize();
    if (l == 12 || l == 13) dir << (l == 12 ? 1 : -1), 0;  // the bridge's points are in a vertical line
    const double reach = group(l) == 2 ? 44 : 36;
    const Eigen::RowVector2d t = p + reach * dir;
    const char* anchor = dir.x() > 0.3 ? "start" : dir.x() < -0.3 ? "end" : "middle";
    const double dy = dir.y() > 0.3 ? 9 : dir.y() < -0.3 ? -2 : 4;
    char buf[600];
    std::snprintf(buf, sizeof buf,
                  "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-width='0.8' opacity='0.8'/>\n"
                  "<circle cx='%.1f' cy='%.1f' r='3' fill='%s' stroke='black' stroke-width='0.8'/>\n"
                  "<text x='%.1f' y='%.1f' text-anchor='%s' fill='white' stroke='black' stroke-width='3' paint-order='stroke'>%d %s</text>\n",
                  p.x(), p.y(), t.x(), t.y(), colour[part_of(l)], p.x(), p.y(), colour[part_of(l)], t.x(), t.y() + dy,
                  anchor, l, names[l]);
    s << buf;
  }
  s << "</g>\n<text x='12' y='24' font-family='sans-serif' font-size='16' fill='white'>" << title << "</text>\n</svg>\n";
  return s.str();
}

std::string xml_escape(const std::string& t) {
  std::string o;
  for (char c : t) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

}  // namespace

Command add_landmarks(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("landmarks", "find A's 32 base points on a mesh (rendered from its front, detected, "
                                              "put back on its surface); writes a base-point file and a picture");
  struct State {
    std::string mesh, out, picture, detector = kMeshLandmarksDetector, truth;
    int size = 480;
    double unit_mm = 1000.0;
  };
  auto st = std::make_shared<State>();
  cmd->add_option("mesh", st->mesh, "the mesh (OBJ, PLY, OFF, glTF): a face, any orientation, any units")->required();
  cmd->add_option("-o,--out", st->out, "the base-point file to write (\"i name vertex x y z\", --base-ref reads it)")->required();
  cmd->add_option("--picture", st->picture, "the picture of the points to write (PNG, or SVG; default: beside -o, <stem>.png)");
  cmd->add_option("--detector", st->detector, "base-point detector spec (see 'mimic list detector')")->capture_default_str();
  cmd->add_option("--size", st->size, "the final render's height in pixels (4:3)")->check(CLI::Range(120, 2000))->capture_default_str();
  cmd->add_option("--truth", st->truth, "a base-point file of the same mesh: prints each point's distance to it");
  cmd->add_option("--unit-mm", st->unit_mm, "millimetres per world unit, for --truth (the face data is in metres)")
      ->check(kPositive)->capture_default_str();
  return {cmd, [st, &g] {
    const Mesh A = read_mesh(st->mesh);
    std::unique_ptr<Detector> detector = g.registry.detector.create(StrategySpec::parse(st->detector));
    const MeshLandmarks m = find_mesh_landmarks(A, *detector, st->size);
    if (!m.found)
      input_error(st->mesh, "no face found in any of " + std::to_string(m.views_tried) +
                                " views of the mesh (its axes and principal axes, four ups each); is it a face?");
    const auto& names = base_point_names();
    const std::vector<std::string> name_list(names.begin(), names.end());
    int missing = 0;
    for (int v : m.vertex) missing += v < 0;
    std::ostringstream header;
    header << "i name vertex(0-based) x y z   (" << std::filesystem::path(st->mesh).filename().string()
           << ", the mesh's frame and units)\nfound by mimic landmarks, " << st->detector << ", score " << m.score;
    std::string picture = st->picture;
    if (picture.empty()) picture = (std::filesystem::path(st->out).parent_path() / std::filesystem::path(st->out).stem()).string() + ".png";
    std::ostringstream title;
    title << xml_escape(std::filesystem::path(st->mesh).filename().string()) << ": " << (kBasePointCount - missing)
          << " base points (" << xml_escape(st->detector) << ", score " << std::round(m.score * 100) / 100 << ")";
    const std::string svg = landmarks_svg(m, title.str());
    OutputBatch batch;
    batch.text(st->out, reference_base_text(name_list, m.vertex, m.points, header.str()));
    batch.text(picture, extension(picture) == ".svg" ? svg : svg_to_png(svg));
    batch.commit();
    std::cout << "wrote " << st->out << " (" << kBasePointCount - missing << " of " << kBasePointCount
              << " points) and " << picture << "; " << m.views_tried << " views, score " << m.score << "\n";
    if (missing && !g.quiet) std::cerr << "landmarks: " << missing << " points fell off the mesh; their rows are nan\n";
    if (!st->truth.empty()) {
      BasePoints truth;
      read_reference_base(st->truth, A, truth);
      std::vector<double> d;
      for (int l = 0; l < kBasePointCount && l < static_cast<int>(truth.ref_anchor.rows()); ++l) {
        const double e = m.vertex[l] < 0 ? NAN : (m.points.row(l) - truth.ref_anchor.row(l)).norm() * st->unit_mm;
        std::printf("%2d %-24s %7.2f mm\n", l, names[l], e);
        if (std::isfinite(e)) d.push_back(e);
      }
      std::sort(d.begin(), d.end());
      if (!d.empty())
        std::printf("median %.2f mm, mean %.2f, max %.2f over %zu points\n",
                    d.size() % 2 ? d[d.size() / 2] : 0.5 * (d[d.size() / 2 - 1] + d[d.size() / 2]),
                    std::accumulate(d.begin(), d.end(), 0.0) / d.size(), d.back(), d.size());
    }
    return 0;
  }};
}

}  // namespace mimic::cli
