// io: reading and writing files, one file per format. This file: camera.json and depth PNGs.
#include "mimic/io/depth_image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "mimic/core/error.hpp"

namespace mimic {

namespace {

// Largest accepted image (docs/bad-input.md): a corrupt header must not make us allocate
// gigabytes before libpng notices the data is missing. Real depth sensors are far below both.
constexpr int kMaxSide = 16384;
constexpr long long kMaxPixels = 1LL << 26;  // 128 MB of uint16, 8192 x 8192

std::string dims(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

// ---- camera.json --------------------------------------------------------------------------

Camera read_camera(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) input_error(path, "cannot open camera file (missing or unreadable)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // What --camera takes, for the messages about a file that is something else.
  const std::string wanted = "--camera takes camera.json, a JSON object with fx fy cx cy width height depth_scale";
  if (text.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) input_error(path, "is a PNG image, not a camera file: " + wanted);
  if (text.find('\0') != std::string::npos) input_error(path, "is a binary file, not a camera file: " + wanted);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Where, not the parser's own words: those quote the bytes it read, which may not be text.
    const size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
    input_error(path, "not valid JSON (line " + std::to_string(line) + "): " + wanted);
  } catch (const nlohmann::json::exception&) {
    input_error(path, "not valid JSON: " + wanted);
  }
  if (!j.is_object()) input_error(path, "a camera file must hold a JSON object");

  auto number = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end()) input_error(path, std::string("missing key \"") + key + "\"");
    if (!it->is_number()) input_error(path, std::string("key \"") + key + "\" is not a number");
    const double x = it->get<double>();
    if (!std::isfinite(x)) input_error(path, std::string("key \"") + key + "\" is not finite");
    return x;
  };
  auto positive = [&](const char* key) {
    const double x = number(key);
    if (!(x > 0)) input_error(path, std::string("key \"") + key + "\" must be positive, got " + std::to_string(x));
    return x;
  };
  auto pixels = [&](const char* key) {
    const double x = positive(key);
    if (x != std::floor(x) || x > kMaxSide)
      input_error(path, std::string("key \"") + key + "\" must be a whole number of pixels up to " +
                            std::to_string(kMaxSide) + ", got " + std::to_string(x));
    return static_cast<int>(x);
  };

  Camera c;
  c.fx = positive("fx");
  c.fy = positive("fy");
  c.cx = number("cx");
  c.cy = number("cy");
  c.width = pixels("width");
  c.height = pixels("height");
  c.depth_scale = positive("depth_scale");
  return c;
}

// ---- 16-bit PNG ---------------------------------------------------------------------------

namespace {

// libpng reports errors by longjmp. Everything that needs cleaning up lives here, in the
// caller's frame, so a jump never skips a destructor.
struct PngRead {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  char error[256] = "";
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;

  ~PngRead() {
    if (png) png_destroy_read_struct(&png, &info, nullptr);
    if (file) std::fclose(file);
  }
};

void on_png_error(png_structp png, png_const_charp msg) {
  auto* r = static_cast<PngRead*>(png_get_error_ptr(png));
  std::snprintf(r->error, sizeof r->error, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}  // ancillary-chunk trouble does not affect depth

// The two libpng stages, each behind its own setjmp; false on a libpng error (message in
// r.error). No locals with destructors here: longjmp would skip them.
bool png_read_header(PngRead& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_init_io(r.png, r.file);
  png_set_sig_bytes(r.png, 8);
  // libpng's own limit (1,000,000 a side) would make a 100000-wide header "corrupt"; mimic's
  // bounds are checked, with their own message, as soon as the header is read.
  png_set_user_limits(r.png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_read_info(r.png, r.info);
  png_get_IHDR(r.png, r.info, &r.width, &r.height, &r.bit_depth, &r.color_type, nullptr, nullptr, nullptr);
  return true;
}
bool png_read_pixels(PngRead& r, png_bytepp rows) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_read_image(r.png, rows);
  png_read_end(r.png, nullptr);
  return true;
}

void check_size(const std::string& path, png_uint_32 w, png_uint_32 h) {
  if (w > static_cast<png_uint_32>(kMaxSide) || h > static_cast<png_uint_32>(kMaxSide) ||
      static_cast<long long>(w) * h > kMaxPixels)
    input_error(path, "the image is " + std::to_string(w) + "x" + std::to_string(h) +
                          "; mimic reads depth images of at most " + std::to_string(kMaxSide) + " pixels a side and " +
                          std::to_string(kMaxPixels) + " pixels");
}

const char* color_name(int type) {
  switch (type) {
    case PNG_COLOR_TYPE_GRAY: return "grayscale";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "grayscale+alpha (2 channels)";
    case PNG_COLOR_TYPE_RGB: return "RGB (3 channels)";
    case PNG_COLOR_TYPE_RGBA: return "RGBA (4 channels)";
    case PNG_COLOR_TYPE_PALETTE: return "palette (indexed colour)";
    default: return "unknown colour type";
  }
}

[[noreturn]] void corrupt_png(const std::string& path, const PngRead& r) {
  input_error(path, std::string("corrupt or truncated PNG (libpng: ") + r.error + ")");
}

// Opens `path` (a `what`: "depth image", "image") as a PNG and reads its header into `r`.
void open_png(const std::string& path, const char* what, PngRead& r) {
  r.file = std::fopen(path.c_str(), "rb");
  if (!r.file) input_error(path, std::string("cannot open ") + what + " (missing or unreadable)");
  png_byte sig[8];
  if (std::fread(sig, 1, 8, r.file) != 8 || png_sig_cmp(sig, 0, 8) != 0) input_error(path, "not a PNG file");
  // The size, straight from IHDR (length, "IHDR", width, height, big-endian), before libpng:
  // png_read_info reads on to the first IDAT, so a header that lies about a short file would
  // be reported as truncated rather than as too large.
  png_byte ihdr[16];
  if (std::fread(ihdr, 1, 16, r.file) == 16 && std::memcmp(ihdr + 4, "IHDR", 4) == 0)
    check_size(path, png_get_uint_32(ihdr + 8), png_get_uint_32(ihdr + 12));
  std::fseek(r.file, 8, SEEK_SET);
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, on_png_error, on_png_warning);
  if (r.png) r.info = png_create_info_struct(r.png);
  if (!r.png || !r.info) throw std::bad_alloc();
  if (!png_read_header(r)) corrupt_png(path, r);
  check_size(path, r.width, r.height);
}

}  // namespace

DepthImage read_depth_png(const std::string& path) {
  PngRead r;
  open_png(path, "depth image", r);
  auto corrupt = [&] { corrupt_png(path, r); };
  if (r.bit_depth != 16 || r.color_type != PNG_COLOR_TYPE_GRAY)
    input_error(path, "a depth image must be a 16-bit single-channel (grayscale) PNG; this one is " +
                          std::to_string(r.bit_depth) + "-bit " + color_name(r.color_type));

  DepthImage img;
  img.width = static_cast<int>(r.width);
  img.height = static_cast<int>(r.height);
  img.z.resize(static_cast<size_t>(img.width) * img.height);
  // libpng writes the rows straight into img.z (interlacing is undone by png_read_image).
  std::vector<png_bytep> rows(img.height);
  for (int v = 0; v < img.height; ++v)
    rows[v] = reinterpret_cast<png_bytep>(img.z.data() + static_cast<size_t>(v) * img.width);
  if (!png_read_pixels(r, rows.data())) corrupt();

  // PNG samples are big-endian; decoding the bytes (rather than png_set_swap) is right on any host.
  for (uint16_t& s : img.z) {
    const auto* b = reinterpret_cast<const unsigned char*>(&s);
    s = static_cast<uint16_t>(b[0] << 8 | b[1]);
  }
  return img;
}

}  // namespace mimic

// ---- intensity images -------------------------------------------------------------------------

namespace mimic {

namespace {

// libpng's transforms to 8-bit grey (palette and low bit depths expanded, alpha dropped,
// colour weighted as Rec. 709 luma), behind their own setjmp like the other stages. A 16-bit
// grey image is kept at 16 bits: an infrared image uses a few hundred of its 65536 levels.
bool png_to_grey(PngRead& r, bool keep16) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_set_expand(r.png);
  if (!keep16) png_set_strip_16(r.png);
  png_set_strip_alpha(r.png);
  if (r.color_type & PNG_COLOR_MASK_COLOR) png_set_rgb_to_gray_fixed(r.png, 1, -1, -1);
  png_read_update_info(r.png, r.info);
  return true;
}

}  // namespace

GreyImage read_grey_png(const std::string& path) {
  PngRead r;
  open_png(path, "image", r);
  auto corrupt = [&] { corrupt_png(path, r); };
  const bool grey16 = r.bit_depth == 16 && !(r.color_type & PNG_COLOR_MASK_COLOR);
  if (!png_to_grey(r, grey16)) corrupt();
  const int W = static_cast<int>(r.width), H = static_cast<int>(r.height);
  const size_t bytes = grey16 ? 2 : 1;
  if (png_get_rowbytes(r.png, r.info) != bytes * W) input_error(path, "an image mimic cannot read as grey");
  std::vector<uint8_t> raw(bytes * W * H);
  std::vector<png_bytep> rows(H);
  for (int v = 0; v < H; ++v) rows[v] = raw.data() + bytes * W * v;
  if (!png_read_pixels(r, rows.data())) corrupt();
  GreyImage img;
  img.width = W, img.height = H;
  img.pixels.resize(static_cast<size_t>(W) * H);
  if (!grey16) {
    img.pixels = std::move(raw);
    return img;
  }
  // 16 bits: stretched so that the brightest 0.5% saturate (PNG samples are big-endian).
  std::vector<uint16_t> s(static_cast<size_t>(W) * H);
  for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<uint16_t>(raw[2 * i] << 8 | raw[2 * i + 1]);
  std::vector<uint16_t> sorted = s;
  const size_t k = sorted.size() - 1 - sorted.size() / 200;
  std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
  const double top = std::max<double>(1, sorted[k]);
  for (size_t i = 0; i < s.size(); ++i) img.pixels[i] = static_cast<uint8_t>(std::min(255.0, std::round(255.0 * s[i] / top)));
  return img;
}

}  // namespace mimic
