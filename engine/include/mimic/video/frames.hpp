#pragma once
// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// This header: the files of a video's frames.
#include <string>
#include <vector>

namespace mimic {

// The files of a video's frames, in order. `spec` is one of
//   - a printf pattern ("depth/frame_%04d.png"): every number from the lowest to the highest
//     that the folder holds; a gap is an InputError naming the first missing file;
//   - a folder: its files ending in `ext` (".png", ".txt"), sorted by name;
//   - a list file (.txt, .lst): one path per line, relative to the list's folder; '#' comments.
// Never empty: no frame at all is an InputError naming `spec`.
std::vector<std::string> list_frames(const std::string& spec, const std::string& ext);

}  // namespace mimic
