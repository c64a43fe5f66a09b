// shrec/shrec.hpp: the C++ interface of shrec (link libshrec_ffi.a).
//
// Include directories: rust_core/shrec-ffi/include, rust_core and the cargo
// target directory's cxxbridge folder (the top-level CMakeLists.txt's
// shrec::ffi target sets all three).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "rust/cxx.h"
#include "shrec-ffi/include/shrec/progress.h"
#include "shrec-ffi/src/bridge.rs.h"

namespace shrec {

// A failed run: the core's message, as it should be shown to the user.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A run stopped because the progress sink returned false.
class Cancelled : public Error {
public:
  Cancelled() : Error("cancelled") {}
};

// A sink that never cancels.
class NoProgress final : public ProgressSink {
public:
  bool report(rust::Str, double) override { return true; }
};

template <class T> constexpr ScalarType scalar_type_of() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return ScalarType::U8;
  else if constexpr (std::is_same_v<T, std::int16_t>) return ScalarType::I16;
  else if constexpr (std::is_same_v<T, std::uint16_t>) return ScalarType::U16;
  else if constexpr (std::is_same_v<T, std::int32_t>) return ScalarType::I32;
  else if constexpr (std::is_same_v<T, float>) return ScalarType::F32;
  else {
    static_assert(std::is_same_v<T, double>, "shrec reads u8, i16, u16, i32, f32 and f64 samples");
    return ScalarType::F64;
  }
}

namespace detail {
template <class F> MeshData rethrow(F &&run) {
  try {
    return run();
  } catch (const rust::Error &e) {
    if (std::strcmp(e.what(), "cancelled") == 0) throw Cancelled();
    throw Error(e.what());
  }
}
}  // namespace detail

// Extract from `count` samples at `scalars` (x fastest) on `geometry`, with
// `gradient_count` floats of gradients (3 per vertex) or none.
template <class T>
MeshData extract(const T *scalars, std::size_t count, const GridGeometry &geometry,
                 const float *gradients, std::size_t gradient_count,
                 const ExtractSettings &settings, ProgressSink &progress) {
  return detail::rethrow([&] {
    return extract_volume(
        rust::Slice<const std::uint8_t>(reinterpret_cast<const std::uint8_t *>(scalars),
                                        count * sizeof(T)),
        scalar_type_of<T>(), geometry,
        rust::Slice<const float>(gradient_count ? gradients : nullptr, gradient_count),
        settings, progress);
  });
}

// Rebuild a triangle mesh (3 floats per vertex, 3 indices per triangle).
inline MeshData remesh(const float *positions, std::size_t position_count,
                       const std::uint32_t *triangles, std::size_t index_count,
                       const RemeshSettings &settings, ProgressSink &progress) {
  return detail::rethrow([&] {
    return remesh_mesh(rust::Slice<const float>(positions, position_count),
                       rust::Slice<const std::uint32_t>(triangles, index_count), settings,
                       progress);
  });
}

}  // namespace shrec
