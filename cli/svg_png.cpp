// svg_to_png: the SVG pictures as PNG, rendered in-process by librsvg (the library behind
// rsvg-convert) onto a cairo surface. librsvg brings some thirty shared libraries (glib, cairo,
// pango, fontconfig, ...), so it is opened only when a PNG is asked for: every other command
// starts without loading them.
#include <cairo.h>
#include <dlfcn.h>
#include <librsvg/rsvg.h>

#include <cmath>
#include <stdexcept>

#include "svg.hpp"

namespace mimic {

namespace {

// The dozen functions svg_to_png calls, looked up in librsvg and its dependencies once.
struct Rsvg {
  decltype(&rsvg_handle_new_from_data) new_from_data;
  decltype(&rsvg_handle_get_intrinsic_size_in_pixels) size_in_pixels;
  decltype(&rsvg_handle_render_document) render_document;
  decltype(&g_object_unref) object_unref;
  decltype(&g_error_free) error_free;
  decltype(&cairo_image_surface_create) surface_create;
  decltype(&cairo_surface_destroy) surface_destroy;
  decltype(&cairo_create) create;
  decltype(&cairo_destroy) destroy;
  decltype(&cairo_set_source_rgb) set_source_rgb;
  decltype(&cairo_paint) paint;
  decltype(&cairo_surface_write_to_png_stream) write_png;

  static const Rsvg& get() {
    static const Rsvg r = [] {
      void* lib = dlopen("librsvg-2.so.2", RTLD_NOW | RTLD_LOCAL);
      if (!lib) throw std::runtime_error(std::string("PNG output needs librsvg (Debian: librsvg2-2): ") + dlerror());
      Rsvg f{};
      auto find = [lib](auto& fn, const char* name) {
        fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, name));
        if (!fn) throw std::runtime_error(std::string("PNG output: librsvg lacks ") + name);
      };
      find(f.new_from_data, "rsvg_handle_new_from_data");
      find(f.size_in_pixels, "rsvg_handle_get_intrinsic_size_in_pixels");
      find(f.render_document, "rsvg_handle_render_document");
      find(f.object_unref, "g_object_unref");
      find(f.error_free, "g_error_free");
      find(f.surface_create, "cairo_image_surface_create");
      find(f.surface_destroy, "cairo_surface_destroy");
      find(f.create, "cairo_create");
      find(f.destroy, "cairo_destroy");
      find(f.set_source_rgb, "cairo_set_source_rgb");
      find(f.paint, "cairo_paint");
      find(f.write_png, "cairo_surface_write_to_png_stream");
      return f;
    }();
    return r;
  }
};

}  // namespace

std::string svg_to_png(const std::string& svg, double scale) {
  const Rsvg& f = Rsvg::get();
  GError* error = nullptr;
  auto fail = [&](const std::string& what) {
    const std::string why = error ? error->message : "unknown error";
    if (error) f.error_free(error);
    throw std::runtime_error("svg_to_png: librsvg cannot " + what + " the picture: " + why);
  };
  RsvgHandle* handle = f.new_from_data(reinterpret_cast<const guint8*>(svg.data()), svg.size(), &error);
  if (!handle) fail("read");
  double w = 0, h = 0;
  if (!f.size_in_pixels(handle, &w, &h) || !(w > 0) || !(h > 0)) {
    f.object_unref(handle);
    throw std::runtime_error("svg_to_png: the picture has no size in pixels");
  }
  const int W = static_cast<int>(std::ceil(w * scale)), H = static_cast<int>(std::ceil(h * scale));
  cairo_surface_t* surface = f.surface_create(CAIRO_FORMAT_ARGB32, W, H);
  cairo_t* cr = f.create(surface);
  f.set_source_rgb(cr, 1, 1, 1);  // on white, as the pictures are meant to be seen
  f.paint(cr);
  const RsvgRectangle viewport{0, 0, static_cast<double>(W), static_cast<double>(H)};
  const bool drawn = f.render_document(handle, cr, &viewport, &error);
  std::string png;
  const auto append = [](void* out, const unsigned char* data, unsigned int n) {
    static_cast<std::string*>(out)->append(reinterpret_cast<const char*>(data), n);
    return CAIRO_STATUS_SUCCESS;
  };
  const bool written = drawn && f.write_png(surface, append, &png) == CAIRO_STATUS_SUCCESS;
  f.destroy(cr);
  f.surface_destroy(surface);
  f.object_unref(handle);
  if (!drawn) fail("render");
  if (!written) throw std::runtime_error("svg_to_png: cairo cannot write the PNG");
  return png;
}

}  // namespace mimic
