// Hostile input: files whose headers claim more than mimic reads (docs/bad-input.md) are refused
// with one message naming the file, exit 2 and no output, before anything is allocated; every
// row of README's "Bad input" table, through the CLI as a user meets it; every fuzz seed and
// kept finding (tests/regress/<target>/) replays through its fuzz target; and a run killed
// with SIGKILL leaves no half-written output.
#include <doctest/doctest.h>
#include <png.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "mimic/io/gltf.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "png_writer.hpp"
#include "targets.hpp"

using mimic::test::contains;
using mimic::test::expect_error;
using mimic::test::write_file;

namespace {

using Case = mimic::test::GridCase;

// The PNG signature and IHDR of a 16-bit grayscale w x h image, and nothing after: a header that lies.
void write_png_header(const std::string& path, png_uint_32 w, png_uint_32 h) {
  FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  REQUIRE(info);
  if (setjmp(png_jmpbuf(png))) FAIL("libpng could not write " << path);
  png_init_io(png, f);
  png_set_user_limits(png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_set_IHDR(png, info, w, h, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

const std::string kPly = "ply\nformat ascii 1.0\nelement vertex 1099511627776\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n";

}  // namespace

TEST_CASE("hostile: a PLY header claiming 2^40 vertices is refused, as target and as reference") {
  const Case c;
  const std::string ply = c.dir + "/huge.ply";
  write_file(ply, kPly);
  expect_error(c.args("-t " + ply), ply + ": the header claims 1099511627776 'vertex' elements; mimic reads at most 50000000",
               c.out);
  write_file(ply, kPly + "element face 1\nproperty list uchar int vertex_indices\n");  // a mesh: OpenMesh's reader
  expect_error(c.args("-r " + ply), ply + ": the header claims 1099511627776", c.out);
}

TEST_CASE("hostile: a binary PLY claiming more vertices than its bytes hold is refused as truncated") {
  const Case c;
  const std::string ply = c.dir + "/short.ply";
  write_file(ply, "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty double x\n"
                  "property double y\nproperty double z\nend_header\n0123456789");
  expect_error(c.args("-t " + ply), ply + ": the header claims 1000000 'vertex' elements, more than the", c.out);
}

TEST_CASE("hostile: OFF and OM headers claiming absurd counts are refused before OpenMesh reserves them") {
  const Case c;
  const std::string off = c.dir + "/huge.off";
  write_file(off, "OFF\n1000000000000 1 0\n0 0 0\n");
  expect_error(c.args("-r " + off), off + ": the header claims 1000000000000 vertices; mimic reads at most", c.out);
  write_file(off, "OFF\n40000000 40000000 0\n0 0 0\n");  // under the limits, not in 20 bytes
  expect_error(c.args("-r " + off), off + ": the header claims 40000000 vertices, more than the", c.out);
  // OpenMesh takes the two words after OFF as the counts, whatever they are: fuzz_mesh found
  // that a comment there made it reserve 2e9 vertices (tests/regress/mesh/off_comment_before_counts).
  write_file(off, "OFF\n# a tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  expect_error(c.args("-r " + off), off + ": the OFF header has no vertex and face counts after 'OFF' (a comment there is not supported)", c.out);
  // OpenMesh takes a first word that starts like OFF and allocates gigabytes for what follows
  // (tests/regress/mesh/off_magic_glued).
  write_file(off, "OFFouter)0R 0 1\n");
  expect_error(c.args("-r " + off), off + ": not an OFF file: its first word is 'OFFouter)0R', not OFF", c.out);
  // OpenMesh skips the rest of the magic's line, so counts there left it reading garbage counts
  // from the end of the file (tests/regress/mesh/off_counts_on_magic_line); a tetrahedron's
  // header on one line is refused with what to change.
  write_file(off, "OFF 4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  expect_error(c.args("-r " + off), off + ": the OFF header's first line must be 'OFF' alone; put the vertex and face counts on the next line", c.out);
  // OpenMesh loops as often as a face's count says (tests/regress/mesh/off_face_count_huge).
  write_file(off, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n99999999999999 0 1 2\n3 1 3 2\n");
  expect_error(c.args("-r " + off), off + ": line 7: face 0 says it has 99999999999999 corners and its line has 3 words after the count",
               c.out);
  // OpenMesh reads the rest as a stream of words: a vertex line of one number made it take the
  // next line's for it, and a face's count from the middle of another face, 0444...4, which it
  // looped on 4294967295 times (tests/regress/mesh/off_vertex_line_short).
  write_file(off, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1\n1 1 0\n3 0 1 2\n3 1 3 2\n");
  expect_error(c.args("-r " + off), off + ": line 5: vertex 2 has 2 numbers where it needs 3 (x y z), one vertex a line", c.out);
  auto error = [&](const std::string& text) {
    write_file(off, text);
    const std::string m = mimic::test::input_error_of([&] { mimic::read_mesh(off); });
    return m.substr(m.find(": ") + 2);
  };
  const std::string v = "0 0 0\n1 0 0\n0 1 0\n1 1 0\n";
  CHECK(error("OFF\n4 2\n" + v + "3 0 1 2\n3 1 3 2\n") ==
        "line 2: the OFF counts line is '4 2', not '<vertices> <faces> <edges>', three whole numbers alone");
  CHECK(error("OFF\n4 2 0 1\n" + v + "3 0 1 2\n3 1 3 2\n").find("line 2: the OFF counts line is") == 0);
  CHECK(error("OFF\n4 2 0\n0 0 0\n1 nan 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n") ==
        "line 4: vertex 1: 'nan' is not a number (a finite float)");
  CHECK(error("OFF\n4 2 0\n" + v + "3 0 1.5 2\n3 1 3 2\n") == "line 7: face 0: '1.5' is not a vertex index");
  // A face's colour OpenMesh reads apart in COFF only: in OFF, as the next face's count.
  CHECK(error("OFF\n4 2 0\n" + v + "3 0 1 2 255 0 0\n3 1 3 2 255 0 0\n") ==
        "line 7: face 0 has 3 words after its 3 corners (a face's colour needs COFF)");
  write_file(off, "COFF\n4 2 0\n" + v + "3 0 1 2 255 0 0\n\n3 1 3 2 255 0 0\n");
  CHECK(mimic::read_mesh(off).n_faces() == 2);
  // Cut short, it reads a face's count from nothing, and loops as often as the one before said.
  CHECK(error("OFF\n4 2 0\n" + v + "3 0 1 2\n") == "the header claims 2 faces and the file ends after 1 (truncated?)");
  CHECK(error("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n").find("the header claims") == 0);
  write_file(off, "OFF BINARY\n");
  expect_error(c.args("-r " + off), off + ": binary OFF is not supported", c.out);
  const std::string om = c.dir + "/huge.om";
  // "OM", triangles, version 2, then 4e9 vertices, 1 face and 3 edges, little-endian.
  write_file(om, std::string("OMT\x02\x00\x28\x6b\xee\x01\x00\x00\x00\x03\x00\x00\x00", 16));
  expect_error(c.args("-r " + om), om + ": the header claims 4000000000 vertices", c.out);
}

TEST_CASE("hostile: a depth PNG header of 100000 x 100000 is refused with the limit") {
  const Case c;
  const std::string png = c.dir + "/huge.png", cam = c.dir + "/camera.json";
  write_png_header(png, 100000, 100000);
  write_file(cam, R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480, "depth_scale": 0.001})");
  expect_error(c.args("-t " + png + " --camera " + cam),
               png + ": the image is 100000x100000; mimic reads depth images of at most 16384 pixels a side and "
                     "67108864 pixels",
               c.out);
  write_png_header(png, 9000, 9000);  // each side allowed, the product not
  expect_error(c.args("-t " + png + " --camera " + cam), png + ": the image is 9000x9000", c.out);
}

TEST_CASE("hostile: a base-point file of more rows than the limit is refused") {
  const Case c;
  const std::string many = c.dir + "/many.txt";
  {
    std::ofstream out(many);
    for (long i = 0; i <= mimic::kMaxBasePoints; ++i) out << "1 2 3\n";
  }
  expect_error(c.args("--base-target " + many), many + ": more than 100000 base points; mimic reads at most that many",
               c.out);
}

TEST_CASE("hostile: an OBJ or XYZ larger than 4 GiB is refused before it is read (a sparse file)") {
  const Case c;
  for (const std::string name : {"/huge.obj", "/huge.xyz"}) {
    const std::string path = c.dir + name;
    write_file(path, "v 0 0 0\n");
    std::filesystem::resize_file(path, (5LL << 30));  // sparse: no disk is used
    expect_error(c.args((name == "/huge.obj" ? "-r " : "-t ") + path),
                 path + ": the file is 5120 MiB; mimic reads at most 4096 MiB", c.out);
    std::filesystem::remove(path);
  }
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;  // its shadow memory cannot live under ulimit -v
#else
constexpr bool kAddressSanitizer = false;
#endif

TEST_CASE("hostile: an input that needs more memory than the process may have is one message, exit 2, no output" *
          doctest::skip(kAddressSanitizer)) {
  const Case c;
  // 40 million vertices are within the reader's limits, and the file holds their bytes (sparse:
  // no disk is used), but not within 1.5 GB of address space.
  const std::string ply = c.dir + "/big.ply";
  const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 40000000\nproperty float x\n"
                             "property float y\nproperty float z\nend_header\n";
  write_file(ply, header);
  std::filesystem::resize_file(ply, header.size() + 40000000LL * 12);
  const std::string args = c.args();
  const auto r = mimic::test::run_mimic("-q transfer -r " + ply + args.substr(args.find(" -t ")),
                                        "sh -c 'ulimit -v 1500000; exec \"$0\" \"$@\"'");
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, "mimic: error: out of memory"));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  CHECK_FALSE(mimic::test::exists(c.out));
  std::filesystem::remove(ply);
}

TEST_CASE("hostile: a PLY header line that is not PLY (an element without a count or with a negative one, a property "
          "without a name or of an unknown type, a format or keyword PLY does not have) is refused") {
  const Case c;
  const std::string ply = c.dir + "/bad.ply";
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex many\nproperty float x\nend_header\n");
  expect_error(c.args("-t " + ply), ply + ": PLY header line 'element vertex many' is not 'element <name> <count>'",
               c.out);
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\nend_header\n");
  expect_error(c.args("-t " + ply), ply + ": the header claims a negative number of 'vertex' elements", c.out);
  // OpenMesh's reader loops forever on a property without a name (tests/regress/mesh/ply_property_without_name).
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_error(c.args("-r " + ply),
               ply + ": PLY header line 'property list uchar int' is not 'property <type> <name>' or 'property list "
                     "<count type> <type> <name>'",
               c.out);
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n0\n");
  expect_error(c.args("-t " + ply), ply + ": unknown PLY property type 'quad'", c.out);
  // And on lines that are no PLY keyword (tests/regress/mesh/ply_unknown_header_line).
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex 1\nproperty\"list uchar int vertex_indices\nend_header\n0\n");
  expect_error(c.args("-r " + ply),
               ply + ": PLY header line 'property\"list uchar int vertex_indices' is none of format, element, property, "
                     "comment, obj_info, end_header",
               c.out);
  // OpenMesh's reader splits the header at a vertical tab and loops on what follows it there
  // (tests/regress/mesh/ply_element_line_trailing): nothing may follow an element's count.
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex 3\vproperty float x\nend_header\n0\n1\n2\n");
  expect_error(c.args("-r " + ply), ply + ": PLY header line 'element vertex 3\vproperty float x' is not 'element <name> <count>'",
               c.out);
  // OpenMesh's ASCII reader loops as often as a face's count says (tests/regress/cloud/ply_face_count_huge).
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                  "32222222222222222222222 0 1 2\n");
  expect_error(c.args("-r " + ply), ply + ": line 13: 'face' 0 says its list has 32222222222222222222 entries and its line has 3 words after the count", c.out);
  expect_error(c.args("-t " + ply), ply + ": line 13: 'face' 0 says its list has", c.out);
  // OpenMesh's binary reader allocates what a list's count says: 2e9 indices took 8 GB.
  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const int32_t face[4] = {2000000000, 0, 1, 2};
  binary.append(reinterpret_cast<const char*>(xyz), sizeof xyz).append(reinterpret_cast<const char*>(face), sizeof face);
  write_file(ply, binary);
  expect_error(c.args("-r " + ply), ply + ": 'face' 0 says its list has 2000000000 entries and 12 bytes are left", c.out);
  expect_error(c.args("-t " + ply), ply + ": 'face' 0 says its list has 2000000000 entries", c.out);
  // A float count (legal PLY) past long long's range, or not a whole number: its message once
  // cast it to an integer, which is undefined (the fuzzer's tests/regress/mesh/ply_list_count_float_huge).
  binary = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nelement face 1\nproperty list float int vertex_indices\nend_header\n";
  const std::string header = binary;
  for (const float count : {1e30f, 2.5f}) {
    const int32_t corners[3] = {0, 1, 2};
    binary = header;
    binary.append(reinterpret_cast<const char*>(xyz), sizeof xyz).append(reinterpret_cast<const char*>(&count), sizeof count);
    binary.append(reinterpret_cast<const char*>(corners), sizeof corners);
    write_file(ply, binary);
    expect_error(c.args("-r " + ply), ply + ": 'face' 0 says its list has " + (count > 3 ? "1e+30" : "2.5") + " entries", c.out);
  }
  write_file(ply, "ply\nformat binary_little_endian 1e\nelement vertex 1\nproperty float x\nend_header\n0\n");
  expect_error(c.args("-r " + ply), ply + ": PLY header line 'format binary_little_endian 1e' is not 'format", c.out);
}

TEST_CASE("hostile: an ASCII PLY line that does not hold exactly its element's values, each of its type, or a file "
          "of more or fewer lines than the header claims, is refused, naming the line") {
  // OpenMesh's reader reads the values as one stream of words: a vertex line of six values made
  // it read the face's count from the fourth, "-1.000000", as 4294967295, and grow a list that
  // long (tests/regress/cloud/ply_vertex_line_long, and the same file as a mesh).
  const Case c;
  const std::string ply = c.dir + "/bad.ply";
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  write_file(ply, head + "0 0 0\n1 0 0\n0 1 0\n-1 0.25 0 -1.000000 0.0 1\n3 0 1 3\n3 0 3 2\n");
  expect_error(c.args("-r " + ply), ply + ": line 13: 'vertex' 3 has 6 values where its properties take 3 (one element a "
                                          "line: 'x y z')", c.out);
  expect_error(c.args("-t " + ply), ply + ": line 13: 'vertex' 3 has 6 values where its properties take 3", c.out);
  // The same through the readers, for the other ways a line can be wrong.
  auto error = [&](const std::string& data) {
    write_file(ply, head + data);
    const std::string mesh = mimic::test::input_error_of([&] { mimic::read_mesh(ply); });
    CHECK(mimic::test::input_error_of([&] { mimic::read_target(ply); }) == mesh);
    return mesh.substr(mesh.find(": ") + 2);
  };
  const std::string v = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  write_file(ply, head + v + "3 0 1 3\n\n3 0 3 2\n\n");  // well formed, blank lines aside: read
  CHECK(mimic::read_mesh(ply).n_faces() == 2);
  CHECK(error("0 0 0\n1 0 0\n0 1\n0 0 1\n3 0 1 3\n3 0 3 2\n") ==
        "line 12: 'vertex' 2 has 2 values and ends before its 'z' (one element a line: 'x y z')");
  CHECK(error(v + "3 0 1 3 7\n3 0 3 2\n") ==
        "line 14: 'face' 0 has 5 values where its properties take 4 (one element a line: '<count> <vertex_indices...>')");
  CHECK(error(v + "-1.000000 0 1 3\n3 0 3 2\n") ==
        "line 14: 'face' 0: the count of its list 'vertex_indices' is '-1.000000', not a whole number (one element a line: "
        "'<count> <vertex_indices...>')");
  CHECK(error(v + "5 0 1 3\n3 0 3 2\n") == "line 14: 'face' 0 says its list has 5 entries and its line has 3 words after the count");
  CHECK(error("0 0 0\n1 0 0\n0 1 0\n0 0 0.0\xb9\n3 0 1 3\n3 0 3 2\n") ==
        "line 13: 'vertex' 3: '0.0\xb9' is not a value of its float 'z' (one element a line: 'x y z')");
  // Of "nan", "1e39" (beyond a float) and "1.5" as an index OpenMesh reads a part or nothing,
  // and then the rest as the next value, or nothing more: a face's count then is whatever was
  // on its stack.
  CHECK(error("0 0 0\n1 0 0\n0 nan 0\n0 0 1\n3 0 1 3\n3 0 3 2\n") ==
        "line 12: 'vertex' 2: 'nan' is not a value of its float 'y' (one element a line: 'x y z')");
  CHECK(error("0 0 0\n1 0 0\n0 1e39 0\n0 0 1\n3 0 1 3\n3 0 3 2\n") ==
        "line 12: 'vertex' 2: '1e39' is not a value of its float 'y' (one element a line: 'x y z')");
  CHECK(error(v + "3 0 1.5 3\n3 0 3 2\n") ==
        "line 14: 'face' 0: '1.5' is not a value of its int 'vertex_indices' (one element a line: '<count> <vertex_indices...>')");
  CHECK(error(v + "300 0 1 3\n3 0 3 2\n").find("says its list has 300 entries and its line has 3") != std::string::npos);
  CHECK(error(v + "3 0 1 3\n") == "the header claims 2 'face' elements and the file ends after 1 (truncated?)");
  CHECK(error(v + "3 0 1 3\n3 0 3 2\n\n3 1 2 3\n") ==
        "line 17: the file goes on after the 6 elements its header claims (4 'vertex', 2 'face'), one a line");
}

TEST_CASE("hostile: a PLY header OpenMesh's reader would read otherwise than it says is refused") {
  // OpenMesh reads the header as a stream of words, the data after a binary one from 12 bytes
  // past the word before end_header, a list but a face's vertex_indices as one value, and some
  // types as others or as nothing: whatever follows is then read from the wrong place, a
  // face's count too, which it takes as it stands.
  const Case c;
  const std::string ply = c.dir + "/bad.ply";
  auto error = [&](const std::string& header, const std::string& data) {
    write_file(ply, "ply\n" + header + "end_header\n" + data);
    const std::string m = mimic::test::input_error_of([&] { mimic::read_mesh(ply); });
    return m.substr(m.find(": ") + 2);
  };
  const std::string v = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string f = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string data = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string om = " (mimic reads PLY meshes with OpenMesh's reader)";
  CHECK(error("comment first\nformat ascii 1.0\n" + v + f, data) ==
        "PLY header line 'comment first' is not 'format ascii|binary_little_endian|binary_big_endian 1.0', which must follow 'ply'");
  CHECK(error("format ascii 1.0\n" + v + "format binary_little_endian 1.0\n" + f, data) ==
        "PLY header line 'format binary_little_endian 1.0' is a second format line");
  CHECK(error("format ascii 1.0 element vertex 3\n" + v + f, data).find("is not 'format") != std::string::npos);
  CHECK(error("format ascii 1.0\nobj_info x element\n" + v + f, data) ==
        "PLY header line 'obj_info x element' holds the keyword 'element' after obj_info");
  write_file(ply, "ply\nformat ascii 1.0\n" + v + f + "end_header 3\n" + data);
  CHECK(mimic::test::input_error_of([&] { mimic::read_mesh(ply); }) == ply + ": PLY header line 'end_header 3' is not 'end_header' alone");
  CHECK(error("format ascii 1.0\n" + v + f + "property uchar float\n", data) ==
        "PLY header line 'property uchar float' names a property 'float', which is a type");
  CHECK(error("format ascii 1.0\n" + v + f + "element face 1\nproperty float q\n", data + "1\n") ==
        "the PLY header has two 'face' elements; OpenMesh's reader reads one" + om);
  CHECK(error("format ascii 1.0\n" + v + f + "property list uchar float texcoord\n", "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 2 0 0\n") ==
        "the PLY property 'list uchar float texcoord' of 'face' is a list, and OpenMesh's reader reads no list but a "
        "face's vertex_indices" + om);
  CHECK(error("format ascii 1.0\n" + v + "element face 1\nproperty list uchar float vertex_indices\n", data) ==
        "the PLY property 'vertex_indices' of 'face' is a list of float; OpenMesh's reader reads a face's vertex indices "
        "as integers" + om);
  CHECK(error("format ascii 1.0\n" + v + "property double red\n" + f, "0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n") ==
        "the PLY property 'double red' of 'vertex' is a colour of doubles; OpenMesh's reader reads colours as floats or "
        "integers" + om);
  // Binary: OpenMesh starts the data a byte late after a comment before end_header, inside the
  // header after a blank at the end of the line before, and reads nothing for an integer x.
  std::string bin;
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) bin.append(reinterpret_cast<const char*>(&x), 4);
  bin += '\3';
  for (int32_t i : {0, 1, 2}) bin.append(reinterpret_cast<const char*>(&i), 4);
  const std::string b = "format binary_little_endian 1.0\n";
  write_file(ply, "ply\n" + b + v + f + "end_header\n" + bin);  // well formed: read
  CHECK(mimic::read_mesh(ply).n_faces() == 1);
  const std::string start = "a binary PLY's header must end with an element or property line and then 'end_header', "
                            "each alone on its line, with no blank at their ends and the same line ending: OpenMesh's "
                            "reader would start the data elsewhere" + om;
  CHECK(error(b + v + f + "comment last\n", bin) == start);
  CHECK(error(b + v + "element face 1\nproperty list uchar int vertex_indices \n", bin) == start);
  CHECK(error(b + v + "element face 1\nproperty list uchar int vertex_indices\r\n", bin) == start);
  CHECK(error(b + "element vertex 3\nproperty int x\nproperty float y\nproperty float z\n" + f, bin) ==
        "the PLY property 'int x' of 'vertex' is not float or double; OpenMesh's reader reads nothing for it in a binary "
        "PLY" + om);
  // And one cut short after a list: OpenMesh would read the next face's count from nothing.
  CHECK(error(b + v + "element face 2\nproperty list uchar int vertex_indices\n", bin) ==
        "the file ends inside 'face' 1 of the 2 its header claims (truncated?)");
}

TEST_CASE("hostile: an OBJ vertex or face line that is not numbers is refused, naming the line") {
  // OpenMesh's OBJ reader aborts on such faces (tests/regress/mesh/obj_garbage_vertex,
  // obj_face_keyword_vtab), so mimic reads every OBJ itself.
  const Case c;
  const std::string obj = c.dir + "/garbage.obj";
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 zz\nf 1 2 3\n");
  expect_error(c.args("-r " + obj), obj + ": line 3: a vertex needs three numbers 'v x y z'", c.out);
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2\n");
  expect_error(c.args("-r " + obj), obj + ": line 5: a face needs at least 3 vertices", c.out);
  // A vertical tab separates words, as in a stream: this face's first vertex is '/1', not a number.
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf\v/1 2 3\n");
  expect_error(c.args("-r " + obj), obj + ": line 4: a face's vertices are numbered from 1 ('f 1 2 3')", c.out);
  write_file(obj, std::string("v 0 0 0\n\0v 1 0 0\n", 18));
  expect_error(c.args("-r " + obj), obj + ": line 2: not an OBJ line (a keyword with a byte that is not printable "
                                          "text; is the file binary?)", c.out);
}

TEST_CASE("hostile: a NaN strategy parameter and an integer out of int's range are refused") {
  const Case c;
  expect_error(c.args("--deform laplacian:weight=nan"), "parameter 'weight' must be a number, got 'nan'", c.out);
  expect_error(c.args("--deform arap:iterations=1e300"), "parameter 'iterations' must be an integer, got '1e300'", c.out);
  expect_error(c.args("--corr ratio:max_error=-1"), "ratio: max_error must be 0 or more", c.out);
  expect_error(c.args("--corr ratio:min_angle=90"), "ratio: min_angle must be in [0, 90) degrees", c.out);
}

// ---- docs/bad-input.md: one test per row group, each file as a user would hand it over ----

namespace {
// The grid case's F.obj as text, with `extra` lines appended (more vertices or faces).
std::string grid_obj(const Case& c, const std::string& extra = "") { return mimic::test::read_file(c.ref) + extra; }
}  // namespace

TEST_CASE("bad input: a mesh that is missing, empty, truncated, garbage, or has a NaN or Inf coordinate") {
  const Case c;
  const std::string obj = c.dir + "/bad.obj";
  expect_error(c.args("-r " + c.dir + "/absent.obj"), c.dir + "/absent.obj: cannot open file (missing or unreadable)",
               c.out);
  write_file(obj, "");
  expect_error(c.args("-r " + obj), obj + ": the mesh has no vertices", c.out);
  const std::string whole = grid_obj(c);
  write_file(obj, whole.substr(0, whole.find("\nf ") + 6));  // cut inside the first face
  expect_error(c.args("-r " + obj), obj + ": line 101: a face needs at least 3 vertices", c.out);
  std::string garbage;
  for (int i = 0; i < 1024; ++i) garbage += static_cast<char>((i * 37) % 256);  // fixed bytes, no newline structure
  write_file(obj, garbage);
  expect_error(c.args("-r " + obj), obj + ": line 1: not an OBJ line", c.out);
  const std::string ply = c.dir + "/bad.ply";
  write_file(ply, garbage);
  expect_error(c.args("-r " + ply), ply + ": not a PLY file (no 'ply' magic)", c.out);
  for (const std::string bad : {"nan", "inf", "-inf"}) {
    write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 " + bad + " 0\nf 1 2 3\n");
    expect_error(c.args("-r " + obj), obj + ": vertex 2 has a non-finite coordinate", c.out);
  }
}

TEST_CASE("bad input: a mesh that is not one clean surface (zero-area or degenerate faces, duplicate or isolated "
          "vertices, non-manifold edges)") {
  const Case c;
  const std::string obj = c.dir + "/bad.obj";
  // The grid's 100 v lines and 162 f lines take lines 1-262. Its vertex 1 is (0, 0, 2.025),
  // 2 is (1, 0, 1.625) and 12 is (1, 1, 1.225); faces 1 2 12 and 1 12 11 hold edge 1-12.
  write_file(obj, grid_obj(c, "v 0.5 0 1.825\nf 1 101 2\n"));  // on the line from 1 to 2
  expect_error(c.args("-r " + obj), obj + ": face 162 (vertices 0, 100, 1) has zero area: its corners lie on one line",
               c.out);
  write_file(obj, grid_obj(c, "f 1 1 2\n"));
  expect_error(c.args("-r " + obj), obj + ": line 263: a face uses the same vertex twice (a degenerate face)", c.out);
  write_file(obj, grid_obj(c, "f 1 2 500\n"));
  expect_error(c.args("-r " + obj), obj + ": line 263: a face names vertex 500, and only 100 are defined before it",
               c.out);
  write_file(obj, grid_obj(c, "v 50 50 50\n"));
  expect_error(c.args("-r " + obj), obj + ": vertex 100 is in no face (an isolated vertex)", c.out);
  // A copy of vertex 1 in a triangle of its own: the surface is torn there.
  write_file(obj, grid_obj(c, "v 0 0 2.025\nv 0 -1 3\nv 1 -1 3\nf 101 102 103\n"));
  expect_error(c.args("-r " + obj),
               obj + ": vertices 0 and 100 are at the same place (a duplicate vertex, or a face split off at a "
                     "non-manifold edge); weld them or remove one",
               c.out);
  // A third face on edge 1-12, and a face along the border edge 1-2 the way its neighbour runs it.
  write_file(obj, grid_obj(c, "v 0.5 0.5 3\nf 12 1 101\n"));
  expect_error(c.args("-r " + obj), obj + ": line 264: the face makes the mesh non-manifold", c.out);
  write_file(obj, grid_obj(c, "v 0.5 -1 1\nf 1 2 101\n"));
  expect_error(c.args("-r " + obj), obj + ": line 264: the face makes the mesh non-manifold", c.out);
  // Through OpenMesh's OFF reader, which drops a face that repeats a vertex without a word.
  const std::string off = c.dir + "/bad.off";
  write_file(off, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 1 3\n");
  expect_error(c.args("-r " + off), off + ": the header claims 2 faces and only 1 could be read", c.out);
}

TEST_CASE("bad input: a mesh of one triangle is read and fitted: its corners are the base points") {
  const Case c;
  const std::string obj = c.dir + "/one.obj", bref = c.dir + "/one_ref.txt", btgt = c.dir + "/one_tgt.txt";
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write_file(bref, "0\n1\n2\n");
  write_file(btgt, "0 0 0.1\n1 0 0.1\n0 1 0.1\n");
  const auto r = mimic::test::run_mimic(c.args("-r " + obj + " --base-ref " + bref + " --base-target " + btgt));
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const mimic::Mesh R = mimic::read_mesh(c.out);
  CHECK(R.n_vertices() == 3);
  CHECK(R.positions().allFinite());
}

TEST_CASE("bad input: a target cloud that is missing, empty, truncated, garbage, or has a NaN coordinate") {
  const Case c;
  const std::string xyz = c.dir + "/bad.xyz", ply = c.dir + "/bad.ply";
  expect_error(c.args("-t " + c.dir + "/absent.xyz"), c.dir + "/absent.xyz: cannot open file", c.out);
  write_file(xyz, "");
  expect_error(c.args("-t " + xyz), xyz + ": the target has no points", c.out);
  write_file(xyz, "0 0 0\n1 0 0\n1 1");
  expect_error(c.args("-t " + xyz), xyz + ": line 3: expected 'x y z' or 'x y z nx ny nz'", c.out);
  write_file(xyz, "0 0 0\nhello world again\n");
  expect_error(c.args("-t " + xyz), xyz + ": line 2: 'hello' is not a number", c.out);
  // A stream's >> stopped at "nan" and the line was skipped as if blank.
  write_file(xyz, "0 0 0\n1 0 0\nnan 1 0\n");
  expect_error(c.args("-t " + xyz), xyz + ": point 2 has a non-finite coordinate", c.out);
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "end_header\n0 0 0\n1 0 0\n");
  expect_error(c.args("-t " + ply), ply + ": the header claims 3 'vertex' elements, more than the 13 bytes after it can "
                                     "hold (truncated?)", c.out);
  write_file(ply, "this is not a PLY\n");
  expect_error(c.args("-t " + ply), ply + ": not a PLY file (no 'ply' magic)", c.out);
}

TEST_CASE("bad input: base points that are missing, empty, garbage, coincide, lie on one line, or name a vertex out "
          "of range") {
  const Case c;
  const std::string b = c.dir + "/b.txt";
  expect_error(c.args("--base-target " + c.dir + "/absent.txt"), c.dir + "/absent.txt: cannot open file", c.out);
  // The file's text, the option that reads it, and the message after the file's name.
  const std::vector<std::array<std::string, 3>> rows = {
      {"# only a comment\n", "--base-target", "no base points in the file"},
      {"hello world\n", "--base-target", "line 1: base point 0: expected 'i name vertex visible x y z' or 'x y z'"},
      {"1 2 3\n1 2 zz\n1 2 4\n5 6 7\n", "--base-target", "line 2: base point 1: 'zz' is not a number"},
      {"11\n11\n81\n88\n", "--base-ref", "base points 0 and 1 are at the same place on the reference (vertex 11)"},
      {"1.1 1 0.945\n1.1 1 0.945\n1.1 1 0.945\n1.1 1 0.945\n", "--base-target", "the usable base points all coincide"},
      {"1 1 0\n2 2 0\n3 3 0\n4 4 0\n", "--base-target", "the usable base points are collinear"},
      // On the reference as points, not vertex ids.
      {"1 1 0\n2 2 1\n3 3 2\n4 4 3\n", "--base-ref", "the usable base points are collinear"},
      {"11\n18\n81\n100\n", "--base-ref", "line 4: base point 3: vertex id 100 is not a vertex of the reference (it has 100)"},
      {"11\n18\n81\n-1\n", "--base-ref", "line 4: base point 3: vertex id -1 is not a vertex of the reference"},
  };
  for (const auto& [text, option, message] : rows) {
    write_file(b, text);
    expect_error(c.args(option + " " + b), b + ": " + message, c.out);
  }
  // A word where a number belongs is refused, not read around: "seven" once made this line a
  // base point at vertex 12. Named by file and line, comments counted.
  const std::string named = "# i name vertex x y z\n0 a 11 0 0 0\nseven nose 12 0 0 0\n2 b 81 0 0 0\n3 c 88 0 0 0\n";
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {named, "line 3: base point 1: 'seven' is not a whole number, and the line's first word, i, is one"},
           {"0 a 11 0 0 0\n1 nose 12.5 0 0 0\n", "line 2: base point 1: '12.5' is not a whole number"},
           {"0 a 11 0 0 0\n1 nose 12 x y z\n", "line 2: base point 1: 'x' is not a number"}}) {
    write_file(b, text);
    expect_error(c.args("--base-ref " + b), b + ": " + message, c.out);
  }
  write_file(b, "0 a 11 1 0 0 0\n1 nose twelve 1 0 0 0\n");
  expect_error(c.args("--base-target " + b), b + ": line 2: base point 1: 'twelve' is not a whole number", c.out);
  // Swapped files: each names the layout it found and asks whether they are swapped.
  write_file(b, "0 a 11 1 0 0 0\n1 b 18 1 1 0 0\n2 c 81 1 0 1 0\n3 d 88 1 1 1 0\n");
  const std::string f6 = c.dir + "/ref6.txt";
  write_file(f6, "0 a 11 0 0 0\n1 b 18 0 0 0\n2 c 81 0 0 0\n3 d 88 0 0 0\n");
  expect_error(c.args("--base-ref " + b), "its 7 words are a target's base point ('i name vertex visible x y z'): are "
                                          "--base-ref and --base-target swapped?", c.out);
  expect_error(c.args("--base-target " + f6), "its 6 words are a reference's base point ('i name vertex x y z'): are "
                                              "--base-ref and --base-target swapped?", c.out);
  // Two target base points at one place are accepted: quantised depth does that (base_points.cpp).
  write_file(b, "1.1 1 0.945\n1.1 1 0.945\n1.1 8 0.945\n8.1 8 0.945\n");
  CHECK(mimic::test::run_mimic(c.args("--base-target " + b)).code == 0);
}

TEST_CASE("bad input: depth that is all zero, 8-bit, RGB, of another size than camera.json says; camera.json "
          "missing or garbage") {
  const Case c;
  const std::string png = c.dir + "/depth.png", cam = c.dir + "/camera.json", px = c.dir + "/px.txt";
  write_file(cam, R"({"fx": 50, "fy": 50, "cx": 19.5, "cy": 14.5, "width": 40, "height": 30, "depth_scale": 0.001})");
  write_file(px, "5 5\n30 5\n5 25\n30 25\n");
  const std::string depth = "-t " + png + " --camera " + cam + " --base-target " + px;
  mimic::test::write_png(png, 40, 30, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(40 * 30, 0));
  expect_error(c.args(depth), png + ": no valid depth", c.out);
  mimic::test::write_png(png, 40, 30, 8, PNG_COLOR_TYPE_GRAY, std::vector<int>(40 * 30, 100));
  expect_error(c.args(depth),
               png + ": a depth image must be a 16-bit single-channel (grayscale) PNG; this one is 8-bit grayscale", c.out);
  mimic::test::write_png(png, 40, 30, 16, PNG_COLOR_TYPE_RGB, std::vector<int>(40 * 30 * 3, 1000));
  expect_error(c.args(depth), png + ": a depth image must be a 16-bit single-channel (grayscale) PNG; this one is 16-bit RGB",
               c.out);
  mimic::test::write_png(png, 20, 30, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(20 * 30, 1000));
  expect_error(c.args(depth), png + ": the depth image is 20x30 but the camera is 40x30", c.out);
  write_file(png, "not an image\n");
  expect_error(c.args(depth), png + ": not a PNG", c.out);
  mimic::test::write_png(png, 40, 30, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(40 * 30, 1000));
  expect_error(c.args("-t " + png + " --camera " + c.dir + "/absent.json --base-target " + px),
               c.dir + "/absent.json: cannot open", c.out);
  write_file(cam, "{\"fx\": 50,");
  expect_error(c.args(depth), cam + ": not valid JSON", c.out);
  // A PNG (the depth image itself, say) as --camera: said so, with no byte of it in the message.
  {
    const auto r = mimic::test::run_mimic(c.args("-t " + png + " --camera " + png + " --base-target " + px));
    CHECK(r.code == 2);
    CHECK(r.out == "mimic: error: " + png + ": is a PNG image, not a camera file: --camera takes camera.json, a JSON "
                   "object with fx fy cx cy width height depth_scale\n");
  }
  write_file(cam, R"({"fx": 50, "fy": 50, "cx": 19.5, "cy": 14.5, "width": 40, "height": 30})");
  expect_error(c.args(depth), cam + ": missing key \"depth_scale\"", c.out);
}

TEST_CASE("bad input: a mesh in millimetres with a target in metres is named as a scale mismatch") {
  const Case c;
  // F scaled by 1000: the grid case's target and base points stay as they are.
  std::string mm;
  std::istringstream in(mimic::test::read_file(c.ref));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string key;
    double x, y, z;
    if (ls >> key && key == "v" && ls >> x >> y >> z)
      mm += "v " + std::to_string(1000 * x) + " " + std::to_string(1000 * y) + " " + std::to_string(1000 * z) + "\n";
    else
      mm += line + "\n";
  }
  const std::string obj = c.dir + "/F_mm.obj";
  write_file(obj, mm);
  expect_error(c.args("-r " + obj), c.btgt + ": the base points spread 1e+03 times narrower than on the reference " +
                                        c.bref + " (millimetres against metres?)",
               c.out);
  // A similarity fits the scale, so that is allowed (the README's way for a target of unknown scale).
  CHECK(mimic::test::run_mimic(c.args("-r " + obj + " --align similarity --radius 1200")).code == 0);
}

TEST_CASE("bad input: options out of range (K, D, NaN or negative weights)") {
  const Case c;
  expect_error(c.args("-k -1"), "--iterations: must be positive (got -1)", c.out);
  expect_error(c.args("-k 0"), "--iterations: must be positive (got 0)", c.out);
  for (const std::string d : {"0", "-1", "nan"})
    expect_error(c.args("--radius " + d), "--radius: must be positive (got " + d + ")", c.out);
  expect_error(c.args("--deform laplacian:weight=nan"), "laplacian: parameter 'weight' must be a number, got 'nan'", c.out);
  expect_error(c.args("--deform laplacian:base_weight=-1"), "laplacian: weights must not be negative", c.out);
  expect_error(c.args("--filter distance:k=-1"), "distance: k must be >= 0", c.out);
  expect_error(c.args("--deform arap:iterations=1e300"), "parameter 'iterations' must be an integer, got '1e300'", c.out);
}

// Each seed in fuzz/corpus/<target>/ and each kept finding in tests/regress/<target>/ through its
// fuzz target's function: refused with InputError or read, never anything else (the sanitized
// suite, scripts/test.sh --sanitize, also sees memory errors and undefined behaviour).
TEST_CASE("hostile: every fuzz seed and kept finding replays without a failure") {
  using Target = void (*)(const uint8_t*, size_t);
  const std::vector<std::pair<std::string, Target>> targets = {
      {"mesh", mimic::fuzz::mesh},   {"cloud", mimic::fuzz::cloud},         {"depth", mimic::fuzz::depth},
      {"camera", mimic::fuzz::camera}, {"base_points", mimic::fuzz::base_points}, {"spec", mimic::fuzz::spec},
      {"frame_pattern", mimic::fuzz::frame_pattern}};
  int replayed = 0;
  for (const auto& [name, run] : targets)
    for (const char* root : {"/fuzz/corpus/", "/tests/regress/"}) {
      const std::filesystem::path dir = std::string(MIMIC_SOURCE_DIR) + root + name;
      if (!std::filesystem::is_directory(dir)) continue;
      for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        CAPTURE(entry.path().string());
        const std::string bytes = mimic::test::read_file(entry.path().string());
        CHECK_NOTHROW(run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
        ++replayed;
      }
    }
  CHECK(replayed >= 20);  // the seeds at least: a moved folder must not make this pass empty
}

namespace {
// Starts `mimic args` (split on spaces, no shell, so the signal reaches mimic itself), waits
// until a file whose name starts with `prefix` appears in `dir` (".tmp-": an output being
// written) or mimic ends, then kills it with SIGKILL. Returns whether it was still running.
bool kill_while_writing(const std::string& args, const std::string& dir, const std::string& prefix = ".tmp-") {
  std::vector<std::string> words{MIMIC_EXE};
  std::istringstream ss(args);
  for (std::string w; ss >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    std::error_code ec;  // `dir` may not exist yet
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().filename().string().rfind(prefix, 0) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        return WIFSIGNALED(status);
      }
    usleep(50);
  }
  return false;
}
}  // namespace

TEST_CASE("hostile: a transfer killed with SIGKILL while writing leaves each output old or whole") {
  const Case c;
  REQUIRE(mimic::test::run_mimic(c.args()).code == 0);
  const std::string stem = c.dir + "/out/R";
  const std::string old_mesh = mimic::test::read_file(c.out), old_report = mimic::test::read_file(stem + ".report.json");
  int killed = 0;
  for (int run = 0; run < 8; ++run) {
    CAPTURE(run);
    // Another answer than the old files' (fewer iterations), so old and new can be told apart.
    killed += kill_while_writing(c.args("--iterations 3"), c.dir + "/out");
    const std::string mesh = mimic::test::read_file(c.out), report = mimic::test::read_file(stem + ".report.json");
    if (mesh != old_mesh) CHECK(mimic::read_mesh(c.out).n_vertices() == 100);  // the new R, whole
    if (report != old_report) CHECK(nlohmann::json::accept(report));
    // A killed run leaves its unfinished files under their .tmp- names; the next run replaces them.
    std::vector<std::filesystem::path> unfinished;
    for (const auto& e : std::filesystem::directory_iterator(c.dir + "/out"))
      if (e.path().filename().string().rfind(".tmp-", 0) == 0) unfinished.push_back(e.path());
    for (const auto& p : unfinished) std::filesystem::remove(p);
  }
  CHECK(killed > 0);  // the kill did land while files were being written
}

TEST_CASE("hostile: a sequence killed with SIGKILL mid-run or while writing leaves no half-written A.glb or "
          "sequence.json") {
  const std::string seqs = mimic::test::shared_path("data/sequences");
  MIMIC_REQUIRE_SHARED(seqs);
  const std::string dir = mimic::test::temp_dir(), out = dir + "/out";
  const std::string args = "-q " + mimic::test::shared_sequence_args(dir, 0, 16, "noisy") + " -o " + out;
  // Mid-run: the frames' temporary file (.frames-A.glb) exists from the first frame on.
  REQUIRE(kill_while_writing(args, out, ".frames-"));
  CHECK_FALSE(mimic::test::exists(out + "/A.glb"));
  CHECK_FALSE(mimic::test::exists(out + "/sequence.json"));
  // While writing: a whole run's outputs first, then runs of another answer (one iteration a
  // frame) killed as their outputs are renamed into place; each file is then the old or a new whole one.
  const auto first = mimic::test::run_mimic(args);
  CAPTURE(first.out);
  REQUIRE(first.code == 0);
  const std::string old_glb = mimic::test::read_file(out + "/A.glb"), old_json = mimic::test::read_file(out + "/sequence.json");
  int killed = 0;
  for (int run = 0; run < 6; ++run) {
    CAPTURE(run);
    killed += kill_while_writing(args + " --frame-iterations 1", out);
    const std::string glb = mimic::test::read_file(out + "/A.glb"), json = mimic::test::read_file(out + "/sequence.json");
    if (glb != old_glb) CHECK(mimic::read_glb_animation(out + "/A.glb").frames.size() == 16);
    if (json != old_json) CHECK(nlohmann::json::accept(json));
  }
  CHECK(killed > 0);
}
