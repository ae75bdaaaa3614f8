#pragma once
// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// This header: the files of a video's frames.
#include <optional>
#include <string>
#include <vector>

namespace mimic {

// A frame pattern ("take 1/depth/frame_%04d.png"), split at its one number. Only the file name's
// %d or %0Nd is expanded, by this code and never by printf: the folder is taken as written, '%'
// and all ("My%20take/"), and so is the rest of the file name.
struct FramePattern {
  std::string folder;      // as written; "" for the working folder
  std::string head, tail;  // the file name before and after the number
  int width = 0;           // %0Nd: N (zero-padded to at least N digits); %d: 0
  // The file of frame k >= 0: folder/head + k + tail.
  std::string name(long k) const;
  // Whether `file_name` is a frame's (head, digits, tail, at this width); its number in `k`.
  bool match(const std::string& file_name, long& k) const;
};

// `text` as a frame pattern. A file name without '%' is no pattern: nullopt (a file or a folder
// of that name). A file name with a '%' must hold exactly one %d or %0Nd (N from 1 to 9) and no
// other '%': anything else is an InputError naming `text`.
std::optional<FramePattern> parse_frame_pattern(const std::string& text);

// The files of a video's frames, in order. `spec` is one of
//   - a frame pattern (see FramePattern; "depth/frame_%04d.png"): every number from the lowest to
//     the highest that the folder holds; a gap is an InputError naming the first missing file;
//   - a folder: its files ending in `ext` (".png", ".txt"), sorted by name;
//   - a list file (.txt, .lst): one path per line, relative to the list's folder; '#' comments.
// A file or folder that exists under the name `spec` is taken as it is, '%' or not.
// Never empty: no frame at all is an InputError naming `spec`.
std::vector<std::string> list_frames(const std::string& spec, const std::string& ext);

}  // namespace mimic
