// io: reading and writing files, one file per format.
#include "mimic/io/gltf.hpp"

#include <tiny_gltf.h>

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mimic/core/error.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"

namespace mimic {

namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT, kUint = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;

// Appends a view of `bytes` bytes at `offset` in buffer 0; returns its index.
int add_view(tinygltf::Model& m, size_t offset, size_t bytes, int target = 0) {
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = offset;
  v.byteLength = bytes;
  v.target = target;
  m.bufferViews.push_back(v);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& m, int view, size_t offset, int component, size_t count, int type,
                 std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = offset;
  a.componentType = component;
  a.count = count;
  a.type = type;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

template <class T>
void append(std::vector<unsigned char>& bin, const T* data, size_t n) {
  const auto* p = reinterpret_cast<const unsigned char*>(data);
  bin.insert(bin.end(), p, p + n * sizeof(T));
}

void put_u32(std::ostream& out, uint32_t v) {  // GLB is little-endian, as is every target here
  out.write(reinterpret_cast<const char*>(&v), 4);
}

}  // namespace

GlbAnimationWriter::GlbAnimationWriter(std::string path, const Mesh& F, double fps)
    : path_(std::move(path)), base_(F.positions()), faces_(F.faces()), fps_(fps) {
  if (!(fps > 0)) throw InputError("the frame rate must be positive");
  normals_.resize(F.n_vertices(), 3);
  for (int v = 0; v < F.n_vertices(); ++v) normals_.row(v) = F.normal(v).transpose();
  const auto slash = path_.find_last_of('/');
  if (slash != std::string::npos) {
    std::error_code ec;
    std::filesystem::create_directories(path_.substr(0, slash), ec);
    if (ec) input_error(path_, "cannot create its folder: " + ec.message());
  }
  tmp_ = (slash == std::string::npos ? std::string() : path_.substr(0, slash + 1)) + ".frames-" +
         path_.substr(slash == std::string::npos ? 0 : slash + 1);
  stream_ = std::fopen(tmp_.c_str(), "w+b");
  if (!stream_) input_error(path_, "cannot write the frames' temporary file " + tmp_);
}

GlbAnimationWriter::~GlbAnimationWriter() {
  if (stream_) std::fclose(stream_);
  std::remove(tmp_.c_str());
}

void GlbAnimationWriter::add_frame(const Points& positions) {
  if (positions.rows() != base_.rows()) throw std::logic_error("GlbAnimationWriter: wrong vertex count");
  std::vector<float> d(3 * base_.rows());
  std::array<float, 6> b{};
  for (int i = 0; i < 3; ++i) b[i] = std::numeric_limits<float>::infinity(), b[3 + i] = -b[i];
  for (long v = 0; v < base_.rows(); ++v)
    for (int i = 0; i < 3; ++i) {
      // float32 minus float32: exact wherever the two are within a factor 2 (Sterbenz), so a
      // player's base + delta gives back the float32 position the guard checked.
      const float x = static_cast<float>(positions(v, i)) - static_cast<float>(base_(v, i));
      d[3 * v + i] = x;
      b[i] = std::min(b[i], x), b[3 + i] = std::max(b[3 + i], x);
    }
  if (std::fwrite(d.data(), sizeof(float), d.size(), stream_) != d.size())
    input_error(path_, "cannot write the frames' temporary file " + tmp_ + " (disk full?)");
  bounds_.push_back(b);
}

void GlbAnimationWriter::write(OutputBatch& batch) {
  const size_t N = bounds_.size(), V = base_.rows();
  if (N == 0) throw std::logic_error("GlbAnimationWriter: no frames");
  // The small part of the binary chunk, in memory: indices, F, times, the weights' nonzeros.
  std::vector<unsigned char> bin;
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "mimic";

  std::vector<uint32_t> idx(faces_.data(), faces_.data() + faces_.size());
  const int a_idx = add_accessor(m, add_view(m, bin.size(), 4 * idx.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER), 0,
                                 kUint, idx.size(), TINYGLTF_TYPE_SCALAR);
  append(bin, idx.data(), idx.size());
  auto vec3 = [&](const Points& P, bool bounds) {
    std::vector<float> f(3 * V);
    std::vector<double> lo(3, 1e300), hi(3, -1e300);
    for (size_t v = 0; v < V; ++v)
      for (int i = 0; i < 3; ++i) {
        f[3 * v + i] = static_cast<float>(P(v, i));
        lo[i] = std::min(lo[i], double(f[3 * v + i])), hi[i] = std::max(hi[i], double(f[3 * v + i]));
      }
    const int a = add_accessor(m, add_view(m, bin.size(), 4 * f.size(), TINYGLTF_TARGET_ARRAY_BUFFER), 0, kFloat, V,
                               TINYGLTF_TYPE_VEC3, bounds ? lo : std::vector<double>{}, bounds ? hi : std::vector<double>{});
    append(bin, f.data(), f.size());
    return a;
  };
  const int a_pos = vec3(base_, true), a_nrm = vec3(normals_, false);

  std::vector<float> times(N);
  for (size_t k = 0; k < N; ++k) times[k] = static_cast<float>(k / fps_);
  const int a_time = add_accessor(m, add_view(m, bin.size(), 4 * N), 0, kFloat, N, TINYGLTF_TYPE_SCALAR,
                                  {times.front()}, {times.back()});
  append(bin, times.data(), N);
  // Keyframe k has weight 1 on target k and 0 elsewhere: an N by N identity, stored sparse
  // (N nonzeros over zeros) so that the file grows linearly with the frames.
  std::vector<uint32_t> nz(N);
  std::vector<float> ones(N, 1.0f);
  for (size_t k = 0; k < N; ++k) nz[k] = static_cast<uint32_t>(k * N + k);
  if (N * N > 0xffffffffull) input_error(path_, "too many frames for one glTF animation (" + std::to_string(N) + ")");
  const int a_w = add_accessor(m, -1, 0, kFloat, N * N, TINYGLTF_TYPE_SCALAR);
  m.accessors[a_w].sparse.isSparse = true;
  m.accessors[a_w].sparse.count = static_cast<int>(N);
  m.accessors[a_w].sparse.indices.bufferView = add_view(m, bin.size(), 4 * N);
  m.accessors[a_w].sparse.indices.byteOffset = 0;
  m.accessors[a_w].sparse.indices.componentType = kUint;
  append(bin, nz.data(), N);
  m.accessors[a_w].sparse.values.bufferView = add_view(m, bin.size(), 4 * N);
  m.accessors[a_w].sparse.values.byteOffset = 0;
  append(bin, ones.data(), N);

  // The morph targets: the streamed frames, one view after the small part.
  const size_t frame_bytes = 12 * V;
  const int v_morph = add_view(m, bin.size(), N * frame_bytes, TINYGLTF_TARGET_ARRAY_BUFFER);
  m.bufferViews[v_morph].byteStride = 12;  // the spec's rule for a view that several accessors share
  tinygltf::Primitive prim;
  prim.attributes = {{"POSITION", a_pos}, {"NORMAL", a_nrm}};
  prim.indices = a_idx;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.name = "A";
  std::vector<tinygltf::Value> names;
  for (size_t k = 0; k < N; ++k) {
    const auto& b = bounds_[k];
    prim.targets.push_back({{"POSITION", add_accessor(m, v_morph, k * frame_bytes, kFloat, V, TINYGLTF_TYPE_VEC3,
                                                      {b[0], b[1], b[2]}, {b[3], b[4], b[5]})}});
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu", k);
    names.emplace_back(std::string(name));
    mesh.weights.push_back(0.0);
  }
  mesh.primitives.push_back(prim);
  mesh.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", tinygltf::Value(names)}});
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = "A";
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  tinygltf::Animation anim;
  anim.name = "performance";
  tinygltf::AnimationSampler sampler;
  sampler.input = a_time;
  sampler.output = a_w;
  sampler.interpolation = "LINEAR";
  anim.samplers.push_back(sampler);
  anim.extras = tinygltf::Value(tinygltf::Value::Object{{"fps", tinygltf::Value(fps_)}});
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  anim.channels.push_back(channel);
  m.animations.push_back(anim);

  // The document from tinygltf, with the one buffer (the GLB's binary chunk) declared.
  std::ostringstream doc;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&m, doc, false, false)) input_error(path_, "cannot serialise the glTF document");
  nlohmann::json j = nlohmann::json::parse(doc.str());
  const size_t bin_bytes = bin.size() + N * frame_bytes;
  j["buffers"] = nlohmann::json::array({{{"byteLength", bin_bytes}}});
  std::string json = j.dump();
  json.resize((json.size() + 3) / 4 * 4, ' ');  // chunks are 4-byte aligned; JSON pads with spaces
  const size_t bin_padded = (bin_bytes + 3) / 4 * 4;

  std::ofstream out(batch.file(path_), std::ios::binary);
  put_u32(out, 0x46546C67);  // "glTF"
  put_u32(out, 2);
  put_u32(out, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin_padded));
  put_u32(out, static_cast<uint32_t>(json.size()));
  put_u32(out, 0x4E4F534A);  // "JSON"
  out.write(json.data(), static_cast<std::streamsize>(json.size()));
  put_u32(out, static_cast<uint32_t>(bin_padded));
  put_u32(out, 0x004E4942);  // "BIN"
  out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  std::fflush(stream_);
  std::rewind(stream_);
  std::vector<char> chunk(1 << 20);
  for (size_t left = N * frame_bytes; left > 0;) {
    const size_t n = std::fread(chunk.data(), 1, std::min(left, chunk.size()), stream_);
    if (n == 0) input_error(path_, "cannot read back the frames' temporary file " + tmp_);
    out.write(chunk.data(), static_cast<std::streamsize>(n));
    left -= n;
  }
  for (size_t i = bin_bytes; i < bin_padded; ++i) out.put('\0');
  out.close();
  if (!out) input_error(path_, "cannot write the file (disk full?)");
}

namespace {
// Accessor `a`'s floats (count * components), dense; sparse accessors are not expected here.
std::vector<float> floats(const tinygltf::Model& m, int a, const std::string& path) {
  if (a < 0 || a >= static_cast<int>(m.accessors.size())) input_error(path, "an accessor index is out of range");
  const tinygltf::Accessor& acc = m.accessors[a];
  const int comps = tinygltf::GetNumComponentsInType(acc.type);
  if (acc.componentType != kFloat || acc.bufferView < 0 || comps < 1) input_error(path, "expected float data in accessor " + std::to_string(a));
  const tinygltf::BufferView& view = m.bufferViews[acc.bufferView];
  const auto& data = m.buffers[view.buffer].data;
  const size_t begin = view.byteOffset + acc.byteOffset, bytes = acc.count * comps * 4;
  if (begin + bytes > data.size()) input_error(path, "accessor " + std::to_string(a) + " runs past its buffer");
  std::vector<float> out(acc.count * comps);
  std::memcpy(out.data(), data.data() + begin, bytes);
  return out;
}
}  // namespace

GlbAnimation read_glb_animation(const std::string& path) {
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&m, &err, &warn, path)) input_error(path, "not a readable glTF binary: " + err);
  if (m.meshes.size() != 1 || m.meshes[0].primitives.size() != 1) input_error(path, "expected one mesh with one primitive");
  const tinygltf::Primitive& prim = m.meshes[0].primitives[0];
  if (!prim.attributes.count("POSITION") || prim.indices < 0) input_error(path, "the mesh has no positions or indices");
  GlbAnimation out;
  const std::vector<float> pos = floats(m, prim.attributes.at("POSITION"), path);
  const long V = static_cast<long>(pos.size() / 3);
  out.base.resize(V, 3);
  for (long i = 0; i < 3 * V; ++i) out.base.data()[i] = pos[i];
  const tinygltf::Accessor& ia = m.accessors[prim.indices];
  const tinygltf::BufferView& iv = m.bufferViews[ia.bufferView];
  if (ia.componentType != kUint || ia.count % 3 != 0) input_error(path, "expected 32-bit triangle indices");
  out.faces.resize(static_cast<long>(ia.count / 3), 3);
  std::memcpy(out.faces.data(), m.buffers[iv.buffer].data.data() + iv.byteOffset + ia.byteOffset, 4 * ia.count);
  for (const auto& target : prim.targets) {
    const std::vector<float> d = floats(m, target.at("POSITION"), path);
    if (static_cast<long>(d.size()) != 3 * V) input_error(path, "a morph target has the wrong vertex count");
    Points P = out.base;
    for (long i = 0; i < 3 * V; ++i) P.data()[i] += d[i];
    out.frames.push_back(std::move(P));
  }
  if (m.animations.size() == 1 && !m.animations[0].samplers.empty()) {
    const std::vector<float> t = floats(m, m.animations[0].samplers[0].input, path);
    // mimic's own files say the rate exactly; others have it as the keyframes' spacing.
    if (m.animations[0].extras.Has("fps")) out.fps = m.animations[0].extras.Get("fps").GetNumberAsDouble();
    else if (t.size() >= 2 && t[1] > t[0]) out.fps = 1.0 / (static_cast<double>(t[1]) - t[0]);
  }
  return out;
}

}  // namespace mimic
