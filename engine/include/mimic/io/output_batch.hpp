#pragma once
// io: reading and writing files, one file per format. Every reader throws InputError("<file>: <problem>").
// This header: the all-or-nothing batch every writer writes through.
#include <string>
#include <utility>
#include <vector>

#include "mimic/geometry/mesh.hpp"

namespace mimic {

// Writes all-or-nothing: each file goes to "<path>.tmp" first and is renamed on commit();
// if the batch is destroyed uncommitted, the temporary files are removed.
class OutputBatch {
 public:
  ~OutputBatch();
  void mesh(const std::string& path, const Mesh& topology, const Points& positions);
  void text(const std::string& path, const std::string& content);
  // For a writer of its own: the temporary path to write `path`'s content to.
  std::string file(const std::string& path);
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> files_;  // tmp, final
  bool committed_ = false;
};

}  // namespace mimic
