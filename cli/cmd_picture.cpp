// `mimic picture`: results side by side, front view, coloured by their distance to a truth.
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/eval/metrics.hpp"
#include "svg.hpp"

namespace mimic::cli {

Command add_picture(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("picture", "draw results side by side, coloured by their distance to a ground truth (SVG, or PNG when -o ends in .png)");
  struct State {
    std::vector<std::string> results, titles;
    std::string truth, reference, out;
    double max_mm = 10.0, unit_mm = 1000.0;
  };
  auto st = std::make_shared<State>();
  cmd->add_option("results", st->results, "result meshes, one panel each (F's topology)")->required();
  cmd->add_option("--truth", st->truth, "G, the ground truth of the same topology")->required();
  cmd->add_option("--reference", st->reference, "F: adds a first panel, G coloured by how far it moved from F");
  cmd->add_option("-o,--out", st->out, "the picture to write: .svg, or .png")->required();
  cmd->add_option("--title", st->titles, "one title per result panel (default: the file names)");
  cmd->add_option("--max-mm", st->max_mm, "distance at the top of the colour scale, mm")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--unit-mm", st->unit_mm, "millimetres per world unit (the face data is in metres)")->capture_default_str();
  return {cmd, [&g, st] {
    if (!st->titles.empty() && st->titles.size() != st->results.size())
      throw InputError("picture: " + std::to_string(st->titles.size()) + " --title for " +
                       std::to_string(st->results.size()) + " results; give one per result or none");
    const Mesh G = read_mesh(st->truth);
    std::vector<Points> shapes;
    std::vector<Eigen::VectorXd> values;
    std::vector<std::string> titles;
    auto distance = [&](const Points& a, const Points& b) { return Eigen::VectorXd((a - b).rowwise().norm() * st->unit_mm); };
    if (!st->reference.empty()) {
      const Mesh F = read_mesh(st->reference);
      check_same_topology(G, st->truth, F, st->reference);
      shapes.push_back(G.positions());
      values.push_back(distance(G.positions(), F.positions()));
      titles.push_back("truth: how far it moved");
    }
    for (size_t i = 0; i < st->results.size(); ++i) {
      const Mesh R = read_mesh(st->results[i]);
      check_same_topology(G, st->truth, R, st->results[i]);
      shapes.push_back(R.positions());
      values.push_back(distance(R.positions(), G.positions()));
      titles.push_back(st->titles.empty() ? std::filesystem::path(st->results[i]).filename().string() : st->titles[i]);
    }
    const std::string svg = error_panels_svg(G.faces(), shapes, values, titles, st->max_mm, "mm");
    OutputBatch batch;
    // A PNG is the same picture, rendered at twice its size for a sharp image on a page.
    batch.text(st->out, extension(st->out) == ".png" ? svg_to_png(svg, 2.0) : svg);
    batch.commit();
    if (!g.quiet) std::cout << "wrote " << st->out << " (" << shapes.size() << " panels)\n";
    return 0;
  }};
}

}  // namespace mimic::cli
