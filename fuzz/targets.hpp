#pragma once
// The fuzz targets' bodies, one per reader and parser. fuzz_target.cpp wraps each as a libFuzzer
// entry point; tests/test_regress.cpp replays the seeds and every kept finding (tests/regress/)
// through the same functions. A reader either succeeds or throws InputError; anything else (another
// exception, a crash, a sanitizer report, an allocation over libFuzzer's -malloc_limit_mb) is
// a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "builtin.hpp"
#include "mimic/depth/depth.hpp"
#include "mimic/core/error.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/video/frames.hpp"

namespace mimic::fuzz {

// The bytes as a per-process file ending in `ext`: the readers take paths and pick the format
// by extension, as the CLI does.
inline std::string as_file(const uint8_t* data, size_t size, const std::string& ext) {
  const std::string path = "/tmp/mimic-fuzz-" + std::to_string(getpid()) + ext;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

template <class F>
void refused_or_read(F&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

// Meshes through the path the CLI's -r takes (read_mesh); the first byte picks the format.
inline void mesh(const uint8_t* data, size_t size) {
  if (size < 1) return;
  static const char* const kExt[] = {".obj", ".ply", ".off", ".stl", ".om"};
  const std::string path = as_file(data + 1, size - 1, kExt[data[0] % 5]);
  refused_or_read([&] { read_mesh(path); });
}

// Targets that are not depth images, as -t reads them (read_target: PLY ascii and binary, XYZ,
// or a mesh), and read_points; the first byte picks the extension.
inline void cloud(const uint8_t* data, size_t size) {
  if (size < 1) return;
  static const char* const kExt[] = {".ply", ".xyz", ".txt"};
  const std::string path = as_file(data + 1, size - 1, kExt[data[0] % 3]);
  refused_or_read([&] { read_target(path); });
  refused_or_read([&] { read_points(path); });
}

// A depth PNG, back-projected with a camera of its size (as with --camera), and a pixel looked
// up as pixel base points are.
inline void depth(const uint8_t* data, size_t size) {
  const std::string path = as_file(data, size, ".png");
  refused_or_read([&] {
    const DepthImage img = read_depth_png(path);
    Camera cam;
    cam.fx = cam.fy = 500, cam.cx = img.width / 2.0, cam.cy = img.height / 2.0;
    cam.width = img.width, cam.height = img.height;
    depth_to_target(img, cam, DepthOptions{}, path);
    depth_pixel_point(img, cam, img.width / 2.0, img.height / 2.0);
  });
}

inline void camera(const uint8_t* data, size_t size) {
  const std::string path = as_file(data, size, ".json");
  refused_or_read([&] { read_camera(path); });
}

// The same bytes as the reference's base points (on a 4 x 4 grid) and as the target's (pixel
// rows allowed), then paired and validated as load_inputs does.
inline void base_points(const uint8_t* data, size_t size) {
  static const Mesh F = [] {
    std::string obj;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) obj += "v " + std::to_string(x) + " " + std::to_string(y) + " 0\n";
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) {
        const std::string a = std::to_string(y * 4 + x + 1), b = std::to_string(y * 4 + x + 2),
                          c = std::to_string(y * 4 + x + 5), d = std::to_string(y * 4 + x + 6);
        obj += "f " + a + " " + b + " " + d + "\nf " + a + " " + d + " " + c + "\n";
      }
    const std::string path = "/tmp/mimic-fuzz-grid-" + std::to_string(getpid()) + ".obj";
    std::ofstream(path) << obj;
    return read_mesh(path);
  }();
  const std::string path = as_file(data, size, ".txt");
  refused_or_read([&] {
    BasePoints base;
    read_reference_base(path, F, base);
    Eigen::MatrixX2d pixels;
    read_target_base(path, base, &pixels);
    std::vector<std::string> warnings;
    base.validate(path, path, &warnings);
    base.select("nose*,1,*eye*corner*");
  });
}

// Pipeline and strategy spec strings (--pipeline, --corr, --filter, --deform, --transfer):
// parsed, then each part created from the built-in registry, which checks its parameters.
inline void spec(const uint8_t* data, size_t size) {
  static const Registry registry = [] {
    Registry r;
    register_builtin_plugins(r);
    return r;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  refused_or_read([&] {
    const PipelineSpec p = PipelineSpec::parse(text);
    (void)p.str();
    registry.correspondence.create(p.correspondence);
    for (const auto& f : p.filters) registry.filter.create(f);
    registry.deformation.create(p.deformation);
  });
  refused_or_read([&] { registry.transfer.create(StrategySpec::parse(text)); });
}

// Frame patterns (--frames, --base-target of a sequence, view --truth): parsed, and when they
// parse, each frame's file name must match the pattern again as the same number; a mismatch
// aborts, which libFuzzer reports as a finding.
inline void frame_pattern(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  refused_or_read([&] {
    const auto p = parse_frame_pattern(text);
    if (!p) return;
    for (long k : {0L, 7L, 42L, 99999L, 123456789L}) {
      const std::string name = p->name(k);
      const std::string leaf = name.substr(name.rfind('/') == std::string::npos ? 0 : name.rfind('/') + 1);
      long back = -1;
      if (name.rfind(p->folder, 0) != 0 || !p->match(leaf, back) || back != k) std::abort();
    }
  });
}

}  // namespace mimic::fuzz
