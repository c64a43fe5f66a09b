// C++ test of the cxx bridge (shrec/shrec.hpp): extract a TwoCubes volume
// with its exact gradients, both written by `shrec gen`, and compare with
// what `shrec extract --grad` made of the same files; then remesh; then the
// errors: a wrong size, a cancelled run, a deliberate panic, a sink that
// throws, and that the library still works after each.
//
// usage: test_cxx VOLUME.nrrd GRADIENTS.nrrd CLI-STATS.json
#include "shrec/shrec.hpp"

extern "C" {
#include "nrrd_min.h"
}

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

static int failures = 0;
#define CHECK(cond, msg)                                                      \
  do {                                                                        \
    if (!(cond)) {                                                            \
      std::fprintf(stderr, "FAIL %s:%d: %s\n", __FILE__, __LINE__, (msg));    \
      failures++;                                                             \
    }                                                                         \
  } while (0)

namespace {

class Recorder : public shrec::ProgressSink {
public:
  int calls = 0;
  int cancel_at = 0;
  bool throw_instead = false;
  std::chrono::steady_clock::time_point asked;
  bool report(rust::Str, double) override {
    ++calls;
    if (cancel_at && calls == cancel_at) {
      asked = std::chrono::steady_clock::now();
      if (throw_instead) throw std::runtime_error("the host's own failure");
      return false;
    }
    return true;
  }
};

template <class F> std::string error_of(F &&f) {
  try {
    f();
  } catch (const shrec::Cancelled &e) {
    return std::string("Cancelled: ") + e.what();
  } catch (const shrec::Error &e) {
    return std::string("Error: ") + e.what();
  }
  return "no error";
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: test_cxx VOLUME.nrrd GRADIENTS.nrrd CLI-STATS.json\n");
    return 2;
  }
  test_nrrd vol, grad;
  CHECK(test_nrrd_read(argv[1], &vol) == 0 && std::string(vol.type) == "float", "volume");
  CHECK(test_nrrd_read(argv[2], &grad) == 0 && grad.sizes[0] == 3, "gradients");
  if (failures) return 1;
  const long expected = test_cli_triangles(argv[3], "\"triangles\":");
  const float *scalars = static_cast<const float *>(vol.data);
  const std::size_t n = vol.sizes[0] * vol.sizes[1] * vol.sizes[2];
  shrec::GridGeometry geometry{{vol.sizes[0], vol.sizes[1], vol.sizes[2]},
                               {vol.spacings[0], vol.spacings[1], vol.spacings[2]},
                               {0, 0, 0}};
  shrec::ExtractSettings settings = shrec::default_extract_settings();
  settings.has_isovalue = true;
  settings.isovalue = vol.isovalue;
  settings.gradient_source = shrec::GradientSource::Input;
  const float *gradients = static_cast<const float *>(grad.data);

  shrec::NoProgress quiet;
  shrec::MeshData mesh = shrec::extract(scalars, n, geometry, gradients, 3 * n, settings, quiet);
  std::printf("C++ API: %zu vertices, %zu triangles; command line: %ld triangles\n",
              mesh.positions.size() / 3, mesh.triangles.size() / 3, expected);
  CHECK(long(mesh.triangles.size() / 3) == expected, "triangle count differs from the command line");
  CHECK(mesh.feature_kinds.size() == mesh.positions.size() / 3, "one feature kind per vertex");
  std::size_t corners = 0;
  for (auto k : mesh.feature_kinds) corners += k == 2;
  std::printf("corner vertices: %zu\n", corners);
  CHECK(corners == 20, "TwoCubes has 20 corners");
  CHECK(std::string(mesh.stats_json).find("\"gradients\":\"input\"") != std::string::npos,
        "stats name the gradient source");

  // The mesh back through the remesher: closed, with the same 20 corners.
  {
    shrec::RemeshSettings rs = shrec::default_remesh_settings();
    rs.cubes = 60;
    shrec::MeshData again =
        shrec::remesh(mesh.positions.data(), mesh.positions.size(), mesh.triangles.data(),
                      mesh.triangles.size(), rs, quiet);
    std::size_t again_corners = 0;
    for (auto k : again.feature_kinds) again_corners += k == 2;
    std::printf("remesh at 60 cubes: %zu triangles, %zu corners\n", again.triangles.size() / 3,
                again_corners);
    CHECK(again.triangles.size() > 0 && again_corners == 20, "remesh keeps the 20 corners");
  }

  std::string e = error_of([&] { shrec::extract(scalars, n - 5, geometry, gradients, 3 * n, settings, quiet); });
  std::printf("wrong size: %s\n", e.c_str());
  CHECK(e == "Error: scalar array has " + std::to_string(n - 5) + " f32 values, expected " +
                 std::to_string(n),
        e.c_str());
  e = error_of([&] { shrec::extract(scalars, n, geometry, gradients, 3 * n - 3, settings, quiet); });
  CHECK(e.find("Error: gradient array has") == 0, e.c_str());
  e = error_of([&] { shrec::extract<float>(nullptr, 0, geometry, nullptr, 0, settings, quiet); });
  CHECK(e.find("Error: gradient source \"input\" needs a gradient array") == 0, e.c_str());

  {
    Recorder r;
    r.cancel_at = 2;
    e = error_of([&] { shrec::extract(scalars, n, geometry, gradients, 3 * n, settings, r); });
    auto back = std::chrono::steady_clock::now();
    CHECK(e == "Cancelled: cancelled", e.c_str());
    std::printf("cancel: returned %.1f ms after the sink asked\n",
                std::chrono::duration<double, std::milli>(back - r.asked).count());
  }
  {
    Recorder r;
    r.cancel_at = 1;
    r.throw_instead = true;
    e = error_of([&] { shrec::extract(scalars, n, geometry, gradients, 3 * n, settings, r); });
    CHECK(e == "Error: the progress sink threw: the host's own failure", e.c_str());
  }
  {
    shrec::ExtractSettings s = settings;
    s.json = "{\"debug_panic_at_stage\": \"merging\"}";
    e = error_of([&] { shrec::extract(scalars, n, geometry, gradients, 3 * n, s, quiet); });
    std::printf("panic: %s\n", e.c_str());
    CHECK(e.find("Error: internal error in shrec") == 0 &&
              e.find("deliberate panic at stage \"merging\"") != std::string::npos,
          e.c_str());
  }
  {
    shrec::ExtractSettings s = settings;
    s.json = "{\"params\": {\"merge\": {\"no_such_parameter\": 1}}}";
    e = error_of([&] { shrec::extract(scalars, n, geometry, gradients, 3 * n, s, quiet); });
    CHECK(e == "Error: options JSON: unknown parameter params.merge.no_such_parameter", e.c_str());
  }
  // Still healthy: the same mesh again.
  shrec::MeshData again = shrec::extract(scalars, n, geometry, gradients, 3 * n, settings, quiet);
  CHECK(again.triangles.size() == mesh.triangles.size() &&
            std::memcmp(again.positions.data(), mesh.positions.data(),
                        mesh.positions.size() * sizeof(float)) == 0,
        "the same mesh after the errors");
  std::free(vol.data);
  std::free(grad.data);
  if (failures) {
    std::fprintf(stderr, "%d checks failed\n", failures);
    return 1;
  }
  std::printf("all C++ checks passed\n");
  return 0;
}
