// A stand-in for a host plugin (a VTK module, a MeshLab filter): a shared
// library with one exported function of its own that links the shrec
// staticlib. tests/ffi/check_exports.sh asserts that its dynamic symbol
// table holds that function and nothing of Rust's or of ours besides.
#include "shrec/shrec.hpp"

extern "C" __attribute__((visibility("default"))) long host_plugin_triangles(
    const float *scalars, std::size_t nx, std::size_t ny, std::size_t nz, double isovalue) {
  try {
    shrec::GridGeometry g{{nx, ny, nz}, {1, 1, 1}, {0, 0, 0}};
    shrec::ExtractSettings s = shrec::default_extract_settings();
    s.has_isovalue = true;
    s.isovalue = isovalue;
    s.method = shrec::Method::Mc;
    shrec::NoProgress quiet;
    return long(shrec::extract(scalars, nx * ny * nz, g, nullptr, 0, s, quiet).triangles.size() / 3);
  } catch (const shrec::Error &) {
    return -1;
  }
}
