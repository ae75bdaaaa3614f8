// The slides' own example: a circle fitted to a heart line (assets/heart), run as the README does.
#include <doctest/doctest.h>

#include "builtin.hpp"
#include "helpers.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/geometry/surface_distance.hpp"

using namespace mimic;

TEST_CASE("heart: the unmatched list shrinks every iteration to nothing and R traces the heart") {
  const std::string a = std::string(MIMIC_SOURCE_DIR) + "/assets/heart/";
  JobOptions opt;
  opt.reference = a + "circle.obj";
  opt.target = a + "heart.ply";
  opt.base_reference = a + "base_circle.txt";
  opt.base_target = a + "base_heart.txt";
  opt.schedule.radius = 0.25;  // as scripts/example.sh runs it; every other setting a default
  Registry reg;
  register_builtin_plugins(reg);
  Inputs in = load_inputs(opt);
  REQUIRE(in.T.size() == 32);
  Scheduler s(make_pipeline(reg, opt.pipeline), opt.schedule);
  const TransferResult r = s.run(in.F, in.T, in.base);
  REQUIRE(r.iterations.size() == 6);
  // The slides' course: 0, 1, 8-24, 31 unmatched at first, none at the end.
  const auto& first = r.iterations.front().unmatched;
  for (int j : {0, 1, 8, 12, 16, 20, 24, 31}) CHECK(std::count(first.begin(), first.end(), j) == 1);
  for (size_t k = 1; k < r.iterations.size(); ++k) {
    CAPTURE(k);
    CHECK(r.iterations[k].unmatched.size() < r.iterations[k - 1].unmatched.size());
  }
  CHECK(r.iterations.back().unmatched.empty());

  Mesh R = in.F;
  R.set_positions(r.positions);
  const SurfaceDistance dist(R, r.positions);
  double mean = 0;
  for (int j = 0; j < in.T.size(); ++j) mean += dist.distance(in.T.points.row(j).transpose()) / in.T.size();
  const double width = in.T.points.col(0).maxCoeff() - in.T.points.col(0).minCoeff();
  MESSAGE("mean distance heart -> R: " << mean << " = " << 100 * mean / width << "% of the heart's width");
  CHECK(mean < 0.02 * width);
  // And it did not get there by doing nothing: the circle was far from the heart.
  const SurfaceDistance start(in.F, in.F.positions());
  double mean0 = 0;
  for (int j = 0; j < in.T.size(); ++j) mean0 += start.distance(in.T.points.row(j).transpose()) / in.T.size();
  CHECK(mean0 > 5 * mean);
}
