// dlib68: dlib's HOG face detector, then its 68-point shape predictor (Kazemi and Sullivan's
// ensemble of regression trees, One Millisecond Face Alignment, 2014), of whose points mimic's
// 32 are iBUG 28-59 (base_point_names). The only file that includes dlib.
//
// The model is Debian's libdlib-data (/usr/share/dlib/shape_predictor_68_face_landmarks.dat,
// 100 MB, read once per process and model file: 0.75 s from the page cache, about 1.8 s from
// disk). Debian gives the file as CC0; the iBUG 300-W images it was trained on are for
// non-commercial research, so check that before using it in a product, or pass your own model
// (same format) with model=FILE.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

#include "mimic/core/error.hpp"
#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

constexpr const char* kDefaultModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

// The model in `file`, read once per process: a run that finds A's points on the mesh and B's
// on the depth holds two detectors (their face searches differ), and each copy would cost a
// second of start-up and 100 MB. A shape predictor is only read after loading, so one copy
// serves every detector, on any thread.
std::shared_ptr<const dlib::shape_predictor> load_model(const std::string& file) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const dlib::shape_predictor>> models;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& model = models[file];
  if (!model) {
    auto m = std::make_shared<dlib::shape_predictor>();
    try {
      dlib::deserialize(file) >> *m;
    } catch (const std::exception& e) {
      models.erase(file);
      // dlib's message runs over lines: one line of it.
      std::string why = e.what();
      std::replace(why.begin(), why.end(), '\n', ' ');
      while (!why.empty() && why.back() == ' ') why.pop_back();
      input_error(file, "not a dlib shape predictor model (" + why + ")");
    }
    model = std::move(m);
  }
  return model;
}

// dlib's HOG face detector, decoded once per process: get_frontal_face_detector() decodes its
// compressed model on every call (0.45-0.75 s here), where a copy costs 0.1 ms. Each detector
// keeps its own copy (its scratch space is its own).
const dlib::frontal_face_detector& face_search_model() {
  static const dlib::frontal_face_detector model = dlib::get_frontal_face_detector();
  return model;
}

class Dlib68 final : public Detector {
 public:
  explicit Dlib68(const Params& p)
      : model_(p.get_string("model")),
        upsample_(p.get_int("upsample")),
        redetect_(p.get_int("redetect")),
        threshold_(p.get_double("threshold")) {
    if (upsample_ < 0 || upsample_ > 2) throw InputError("dlib68: upsample must be 0, 1 or 2");
    predictor_ = load_model(model_);
    if (predictor_->num_parts() != 68) input_error(model_, "the model predicts " + std::to_string(predictor_->num_parts()) +
                                                            " points, not the 68 of the iBUG markup");
    detector_ = face_search_model();
  }

  Detection detect(const GreyImage& image, const PixelBox& near, bool alternatives) override {
    Detection d;
    d.pixels.setConstant(kBasePointCount, 2, std::numeric_limits<double>::quiet_NaN());
    if (image.width <= 0 || image.height <= 0) return d;
    dlib::array2d<unsigned char> img(image.height, image.width);
    for (int v = 0; v < image.height; ++v)
      for (int u = 0; u < image.width; ++u) img[v][u] = image.at(u, v);
    dlib::rectangle face;
    dlib::full_object_detection shape;
    // A video: the predictor straight on the last face (the head moves little from frame to
    // frame, and the predictor costs about a millisecond where the face search costs 50),
    // kept only if the face it finds is as large as the last; the face search every
    // `redetect` frames, or when that fails, first around the last face, then everywhere.
    // Every 20 frames rather than 10 took the shared videos with no base-point file from 0.568 /
    // 0.560 / 0.569 of the lower baseline to 0.544 / 0.550 / 0.509, jitter as low or lower, and
    // detection from 10-13 to 9-11 ms a frame (30: s01's jitter 1.4 -> 2.7 times the truth's).
    bool tracked = false;
    if (!near.empty() && tracked_ < redetect_) {
      face = dlib::rectangle(near.u0, near.v0, near.u1 - 1, near.v1 - 1);
      shape = (*predictor_)(img, face);
      const double size = spread(shape);
      tracked = last_size_ > 0 && size > 0.8 * last_size_ && size < 1.25 * last_size_;
    }
    if (tracked) {
      ++tracked_;
    } else {
      bool found = !near.empty() && find(img, crop(near, image), face);
      if (!found) found = find(img, dlib::rectangle(0, 0, image.width - 1, image.height - 1), face);
      if (!found) {
        last_size_ = 0;
        return d;
      }
      shape = (*predictor_)(img, face);
      // The predictor from boxes 10% larger and smaller and a tenth of the face higher and
      // lower: the caller picks (Detection::alternatives).
      if (alternatives)
        for (double s : {0.9, 1.0, 1.1})
          for (double dv : {-0.1, 0.0, 0.1}) {
            if (s == 1.0 && dv == 0.0) continue;
            const dlib::drectangle b = dlib::centered_rect(dlib::center(face) + dlib::dpoint(0, dv * face.height()),
                                                           s * face.width(), s * face.height());
            d.alternatives.push_back(points((*predictor_)(
                img, dlib::rectangle(std::lround(b.left()), std::lround(b.top()), std::lround(b.right()), std::lround(b.bottom())))));
          }
    }
    d.pixels = points(shape);
    last_size_ = spread(shape);
    // The next frame's face: this one's box, moved with the points' centre.
    const dlib::point c = centre(shape);
    if (!tracked) box_offset_ = face.tl_corner() - c, box_size_ = dlib::point(face.width(), face.height());
    const dlib::point tl = c + box_offset_;
    d.face = {static_cast<int>(tl.x()), static_cast<int>(tl.y()), static_cast<int>(tl.x() + box_size_.x()),
              static_cast<int>(tl.y() + box_size_.y())};
    d.score = score_;
    d.found = true;
    return d;
  }

 private:
  // `near` grown by half its size each way, within the image.
  static dlib::rectangle crop(const PixelBox& b, const GreyImage& image) {
    const int w = b.u1 - b.u0, h = b.v1 - b.v0;
    return dlib::rectangle(std::max(0, b.u0 - w / 2), std::max(0, b.v0 - h / 2), std::min(image.width, b.u1 + w / 2) - 1,
                           std::min(image.height, b.v1 + h / 2) - 1);
  }

  // The best-scoring face in `area` of `img`, upsampled `upsample_` times (dlib's HOG window is
  // 80 pixels: a face a depth camera sees across a room is smaller).
  bool find(const dlib::array2d<unsigned char>& img, const dlib::rectangle& area, dlib::rectangle& face) {
    dlib::array2d<unsigned char> part, big;
    dlib::extract_image_chip(img, dlib::chip_details(dlib::drectangle(area), dlib::chip_dims(area.height(), area.width())), part);
    const double scale = std::pow(2.0, upsample_);
    for (int i = 0; i < upsample_; ++i) {
      dlib::pyramid_up(part, big, dlib::pyramid_down<2>());
      dlib::swap(part, big);
    }
    std::vector<std::pair<double, dlib::rectangle>> found;
    detector_(part, found, threshold_);
    if (found.empty()) return false;
    size_t best = 0;
    for (size_t i = 1; i < found.size(); ++i)
      if (found[i].first > found[best].first) best = i;
    const dlib::rectangle& r = found[best].second;
    face = dlib::rectangle(area.left() + std::lround(r.left() / scale), area.top() + std::lround(r.top() / scale),
                           area.left() + std::lround(r.right() / scale), area.top() + std::lround(r.bottom() / scale));
    score_ = found[best].first;
    tracked_ = 0;
    return true;
  }

  // mimic's 32 of the predictor's 68, #32 by 2.
  static Eigen::MatrixX2d points(const dlib::full_object_detection& s) {
    Eigen::MatrixX2d px(kBasePointCount, 2);
    for (int l = 0; l < kBasePointCount; ++l) px.row(l) << double(s.part(ibug_index(l)).x()), double(s.part(ibug_index(l)).y());
    return px;
  }

  // The points' RMS distance from their centre, pixels: the face's size.
  static double spread(const dlib::full_object_detection& s) {
    const dlib::point c = centre(s);
    double sum = 0;
    for (int l = 0; l < kBasePointCount; ++l) sum += dlib::length_squared(s.part(ibug_index(l)) - c);
    return std::sqrt(sum / kBasePointCount);
  }
  static dlib::point centre(const dlib::full_object_detection& s) {
    double u = 0, v = 0;
    for (int l = 0; l < kBasePointCount; ++l) u += s.part(ibug_index(l)).x(), v += s.part(ibug_index(l)).y();
    return dlib::point(std::lround(u / kBasePointCount), std::lround(v / kBasePointCount));
  }

  std::string model_;
  int upsample_, redetect_;
  double threshold_;
  double score_ = 0.0;
  // What tracking keeps from frame to frame: frames since the last face search, the points'
  // size then, and the face's box relative to the points' centre.
  int tracked_ = 0;
  double last_size_ = 0.0;
  dlib::point box_offset_, box_size_;
  dlib::frontal_face_detector detector_;
  std::shared_ptr<const dlib::shape_predictor> predictor_;  // shared (load_model)
};

}  // namespace

StrategyInfo<Detector> dlib68_info() {
  return {"dlib68",
          "dlib's HOG face detector and 68-point shape predictor (iBUG 300-W markup); mimic's 32 are iBUG 28-59",
          {{"model", ParamType::Text, kDefaultModel, "the shape predictor model file (dlib's format, 68 points)", {}},
           {"upsample", ParamType::Int, "1", "times the image is doubled before the face search (0-2): faces under 80 px need it", {}},
           {"redetect", ParamType::Int, "20", "a video's frames between face searches: the predictor follows the last face in between", {}},
           {"threshold", ParamType::Double, "-0.6", "the face detector's score threshold (the best face above it is taken); lower finds more faces in a shading, and more wrong ones", {}}},
          [](const Params& p) { return std::make_unique<Dlib68>(p); }};
}

}  // namespace mimic
