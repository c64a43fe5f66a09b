#!/usr/bin/env bash
# Installs what the tests need and runs every test of the project.
# Exits non-zero when any test fails. Used by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  # invesalius-examples: Debian's real head CT (Cranium.inv3), read and
  # extracted by rust_core/shrec-cli/tests/cranium.rs, which must not skip here.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq build-essential pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core invesalius-examples >/dev/null
  # libcgal-demo: the sharp CAD meshes (fandisk, anchor, ...) that
  # rust_core/shrec-cli/tests/remesh.rs rebuilds, which must not skip here.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libcgal-demo >/dev/null
  # The C ABI's tests (ctest): CMake, pytest and numpy for the ctypes test
  # (Debian's python, /usr/bin/python3), valgrind for the memory checks.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends cmake python3-pytest python3-numpy valgrind >/dev/null
  # The VTK filter and ParaView plugin (ParaView 5.11's own VTK, pvpython,
  # pvbatch under OpenMPI), with what paraview-dev needs but does not
  # declare (../shared/spec/hosts.md), and Xvfb for the render test.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    paraview paraview-dev python3-paraview openmpi-bin xvfb xauth \
    qtbase5-dev libqt5svg5-dev qttools5-dev libqt5opengl5-dev qtxmlpatterns5-dev-tools \
    libxml2-dev libhdf5-mpi-dev libutfcpp-dev libboost-dev libtheora-dev libavformat-dev \
    libavcodec-dev libavutil-dev libswscale-dev libswresample-dev libgl2ps-dev libpng-dev \
    libnetcdf-dev libgdal-dev libx11-dev libeigen3-dev mpi-default-dev libglew-dev libgl-dev \
    libpython3-dev libexpat1-dev liblzma-dev liblz4-dev libdouble-conversion-dev libjpeg-dev \
    libtiff-dev libfreetype-dev zlib1g-dev >/dev/null
  # Blender 3.4 and pyopenvdb inside it, for the add-on's test.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends blender python3-openvdb xdotool >/dev/null
  # MeshLab 2020.09, and its source package for the plugin's headers.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends meshlab dpkg-dev >/dev/null
  bash scripts/meshlab-source.sh target/meshlab-src
  export SHREC_REQUIRE_HOSTS=1
  export SHREC_REQUIRE_CT=1 SHREC_REQUIRE_CGAL=1
fi
if [ -f /usr/share/doc/libcgal-dev/data.tar.gz ]; then
  bash scripts/cgal-meshes.sh target/cgal-meshes
  export SHREC_CGAL_MESHES="$PWD/target/cgal-meshes"
fi
[ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy -q --workspace --all-targets -- -D warnings
echo "== cargo test"
cargo test --workspace 2>&1 | tee target/cargo-test.log
status=${PIPESTATUS[0]}
[ "$status" = 0 ] || exit "$status"
# One line over all test binaries, in the plain form CI reads.
awk '/^test result:/ { p += $4; f += $6; i += $8 } END { printf "cargo total: %d passed, %d failed, %d skipped\n", p, f, i }' target/cargo-test.log
echo "== ctest (C ABI from C, C++ and Python; VTK filter, ParaView plugin, Blender add-on)"
build=target/cmake-build
if ! { cmake -S . -B "$build" -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DSHREC_REQUIRE_HOSTS="${SHREC_REQUIRE_HOSTS:-0}" &&
  cmake --build "$build" -j "$(nproc)"; } >target/cmake-build.log 2>&1; then
  tail -60 target/cmake-build.log
  echo "cmake build failed (whole log: target/cmake-build.log)"
  exit 1
fi
set +e
ctest --test-dir "$build" --output-on-failure 2>&1 | tee target/ctest.log
status=${PIPESTATUS[0]}
set -e
# pytest runs inside ctest; its own summary line, as it printed it.
grep -hE "^[0-9]+ (passed|failed)" "$build/Testing/Temporary/LastTest.log" | sed 's/^/pytest: /' || true
exit "$status"
