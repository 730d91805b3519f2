#!/usr/bin/env bash
# flue set-up on Debian 12: installs what is missing, builds Release, then runs
# the demo or the tests. Safe to run again: installed packages and a configured
# build are reused.
#
#   ./scripts/setup.sh demo    install, build, simulate the sample flight (once), run flue on it
#   ./scripts/setup.sh test    install, build, run the whole test suite, which replays each
#                              fuzz harness on its committed corpus (FuzzReplay.NAME, seconds);
#                              with FLUE_FUZZ_SECONDS=N also each fuzzer (tests/fuzz) N seconds
#                              in build-fuzz (default 0: none; build-fuzz is a second, clang
#                              build of ~20 min here: fuzzing runs by hand, scripts/fuzz.sh)
#   ./scripts/setup.sh test --sanitize
#                              the libraries, unit tests and replays built with ASan + UBSan
#                              into build-asan (cmake -DFLUE_SANITIZE=ON), the unit tests run there
#   ./scripts/setup.sh build   install and build only
set -euo pipefail

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }

action=${1:-build}
case "$action" in
  demo|test|build) ;;
  -h|--help) usage; exit 0 ;;
  *) echo "setup.sh: unknown action '$action'" >&2; usage >&2; exit 2 ;;
esac
sanitize=0
if [[ ${2:-} == --sanitize && $action == test ]]; then
  sanitize=1
elif [[ -n ${2:-} ]]; then
  echo "setup.sh: unknown option '${2}'" >&2; usage >&2; exit 2
fi

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if ((sanitize)); then
  build_dir=${FLUE_BUILD_DIR:-$repo/build-asan}
else
  build_dir=${FLUE_BUILD_DIR:-$repo/build}
fi

# The toolchain and every library flue links or runs (ARCHITECTURE.md).
packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev libopencv-dev libceres-dev libpcl-dev libvtk9-dev libopenmesh-dev colmap
  libglfw3-dev libosmesa6-dev libgl-dev libimgui-dev xvfb
  libcli11-dev libspdlog-dev libyaml-cpp-dev nlohmann-json3-dev libsqlite3-dev libtiff-dev
  libtinyobjloader-dev libapriltag-dev  # libapriltag: tag36h11 rendering (simulator) and detection (flue tags)
  libzstd-dev liblz4-dev zlib1g-dev libpng-dev  # flue_import: MCAP chunks, CRC32, PNG frames
  librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libtf2-msgs-dev  # ROS 1 bags
  libgtest-dev libgmock-dev libbenchmark-dev
  gdal-bin libvips-tools  # the tests open flue's wall images in the tools users have
  chromium poppler-utils  # flue report --pdf prints with headless Chromium; its tests open the report, pdfinfo/pdftoppm the PDF
  # tests/import/writers: ROS 1 bags written by rosbag itself; PNG/JPEG for their images
  python3-rosbag python3-sensor-msgs python3-geometry-msgs python3-nav-msgs python3-tf2-msgs
  python3-numpy python3-yaml python3-pil
  libssl-dev  # OpenSSL's SHA-256: MAVLink 2 message signing
  clang libclang-rt-dev  # libFuzzer and the sanitizer runtimes of tests/fuzz (scripts/fuzz.sh)
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
# Node.js runs the tests' fake vehicle (node-mavlink); any node >= 18 will do.
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)

if ((${#missing[@]})); then
  echo "setup.sh: installing ${#missing[@]} package(s): ${missing[*]}"
  if [[ $(id -u) -eq 0 ]]; then
    as_root=()
  elif command -v sudo >/dev/null; then
    as_root=(sudo)
  else
    echo "setup.sh: need root or sudo to install: ${missing[*]}" >&2
    exit 1
  fi
  "${as_root[@]}" apt-get update
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all ${#packages[@]} packages present"
fi

# The fake vehicle of the mission-upload tests: node-mavlink, an independent
# MAVLink implementation, from the npm registry.
vehicle="$repo/tests/app/vehicle"
if [[ ! -d "$vehicle/node_modules/node-mavlink" ]]; then
  if ! (cd "$vehicle" && npm install --no-audit --no-fund --no-package-lock); then
    echo "setup.sh: npm could not install node-mavlink; the mission-upload tests will fail" \
      "(FLUE_ALLOW_MISSING_PEERS=1 makes them skip)" >&2
    if [[ "$action" == test && "${FLUE_ALLOW_MISSING_PEERS:-0}" != 1 ]]; then exit 1; fi
  fi
fi

# The independent ROS 2 writers of the import tests: @mcap/core and
# @foxglove/rosmsg2-serialization (tests/import/writers/package.json).
writers="$repo/tests/import/writers"
if [[ ! -d "$writers/node_modules/@mcap/core" ]]; then
  if ! (cd "$writers" && npm install --no-audit --no-fund --no-package-lock); then
    echo "setup.sh: npm could not install @mcap/core; the MCAP and .db3 writer tests will be skipped" >&2
  fi
fi

# OpenSeadragon, which the build embeds into flue so that every report carries
# it (pipeline/report_site/package.json); configured again once installed.
report_site="$repo/pipeline/report_site"
if [[ ! -f "$report_site/node_modules/openseadragon/build/openseadragon/openseadragon.min.js" ]]; then
  if (cd "$report_site" && npm install --no-audit --no-fund --no-package-lock); then
    if [[ -f "$build_dir/build.ninja" ]]; then cmake "$build_dir" >/dev/null; fi
  else
    echo "setup.sh: npm could not install openseadragon; flue report will refuse to run" >&2
  fi
fi

if [[ ! -f "$build_dir/build.ninja" ]]; then
  if ((sanitize)); then
    cmake -S "$repo" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLUE_SANITIZE=ON \
      -DFLUE_BUILD_BENCHMARKS=OFF
  else
    cmake -S "$repo" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
  fi
fi
# Two cores and heavy headers: one compile job per core.
if ((sanitize)); then
  # The executables that hold unit tests (and what they run: the flue binary).
  cmake --build "$build_dir" --target flue_io_tests flue_import_tests flue_pipeline_tests \
    flue_planning_tests flue_reconstruction_tests flue_fusion_tests flue_tags_tests \
    flue_render_tests flue_simulation_tests flue_vtk_tests flue_review_tests \
    flue_fuzz_replays -- -j"$(nproc)"
else
  cmake --build "$build_dir" -- -j"$(nproc)"
fi

case "$action" in
  demo)
    # The embedded sample: a simulated 300-pair flight in the industrial
    # chimney, made once and reused; then everything flue can do so far.
    sample="$build_dir/sample"
    sample_args=(--preset industrial --frames 300 --size 960x600 --seed 1)
    stamp="$sample/.flue-sample-args"
    if [[ ! -f "$stamp" || "$(cat "$stamp")" != "$("$build_dir/app/flue" --version) ${sample_args[*]}" ]]; then
      # A new sample makes the dense workspace stale: the dense job resumes by
      # path and stage, and would report the old flight's results as done.
      rm -rf "$sample" "$build_dir/sample_dense"
      "$build_dir/app/flue" simulate "${sample_args[@]}" --out "$sample"
      echo "$("$build_dir/app/flue" --version) ${sample_args[*]}" > "$stamp"
    else
      echo "setup.sh: reusing the sample flight in $sample"
    fi
    "$build_dir/app/flue" check "$sample"
    # The on-site reconstruction (its ATE against the simulator's truth in the
    # summary), then its textured wall mesh unwrapped into orthoimages (colour
    # from the atlas).
    "$build_dir/app/flue" fast "$sample" --truth "$sample/ground_truth/trajectory.csv" \
      --out "$build_dir/sample_fast"
    "$build_dir/app/flue" devignette "$sample" --model "$build_dir/sample_fast/sparse" \
      --out "$build_dir/sample_devignette" --apply --crop
    "$build_dir/app/flue" unwrap "$build_dir/sample_fast/mesh_textured.obj" --cone --mm-per-px 4 \
      --out "$build_dir/sample_wall"
    # The dense job on the devignetted, cropped flight from flue fast's map
    # (its refined poses and points: no COLMAP sparse stage; resumes if
    # interrupted; every 2nd pair to the CPU stereo so the demo stays in
    # minutes), meshed by flue's mesher at 5 mm, then unwrapped on the fast
    # mesh's pixel grid.
    "$build_dir/app/flue" dense "$build_dir/sample_devignette/flight" \
      --from-fast "$build_dir/sample_fast" --out "$build_dir/sample_dense" --cpu-every 2 \
      --project "$build_dir/sample_project.db"
    "$build_dir/app/flue" unwrap "$build_dir/sample_dense/dense/meshed-flue.ply" --mm-per-px 4 \
      --axis-from "$build_dir/sample_wall/wall.json" --out "$build_dir/sample_wall_dense"
    "$build_dir/app/flue" jobs "$build_dir/sample_project.db"
    # The review project: the dense wall, the flight with the refined poses
    # (source images), the fast mesh (3D view); a defect marked by command, the
    # reinspection planned from the project, and flue-review replaying a short
    # session into a screenshot (headless on OSMesa without a desktop).
    db="$build_dir/sample_project.db"
    "$build_dir/app/flue" project "$db" --wall "$build_dir/sample_wall_dense" --flight "$sample" \
      --poses "$build_dir/sample_fast/trajectory.tum" --mesh "$build_dir/sample_fast/mesh.ply"
    if [[ "$("$build_dir/app/flue" defects list "$db" --json)" == "[]" ]]; then
      "$build_dir/app/flue" defects add "$db" --u 3.2 --v 4.1 --category crack --severity 4 \
        --note "demo: marked by command"
    fi
    "$build_dir/app/flue" defects list "$db"
    "$build_dir/app/flue" plan reinspect "$db" --out "$build_dir/sample_reinspect"
    # The deliverable: the web report (open index.html from disk) and its PDF.
    "$build_dir/app/flue" report "$db" --out "$build_dir/sample_report" --pdf
    printf 'fit\nselect 1\nfit\nframes 3\nscreenshot %s\nquit\n' "$build_dir/sample_review.png" \
      > "$build_dir/sample_review.txt"
    review=("$build_dir/app/flue-review" "$db" --script "$build_dir/sample_review.txt")
    [[ -n "${DISPLAY:-}" ]] || review+=(--offscreen)  # headless on OSMesa
    "${review[@]}"
    echo "setup.sh: \`$build_dir/app/flue-review $db\` opens the project; its screenshot: $build_dir/sample_review.png"
    echo "setup.sh: the report: $build_dir/sample_report/index.html and report.pdf"
    ;;
  test)
    if ((sanitize)); then
      # Leaks are reported too; a finding fails the test (halt_on_error).
      export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1}
      export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
      export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$repo/tests/sanitizer/lsan.supp}
      ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" -L unit
    else
      ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)"
      # Each harness a few seconds on its seeds: a reader that crashes on them,
      # or on what libFuzzer makes of them at once, fails the suite.
      # Off unless FLUE_FUZZ_SECONDS is set: build-fuzz is a second (clang) build,
      # about 20 minutes from scratch on two cores, past CI's time.
      if [[ ${FLUE_FUZZ_SECONDS:-0} != 0 ]]; then
        "$repo/scripts/fuzz.sh" all "${FLUE_FUZZ_SECONDS}"
      fi
    fi
    ;;
esac
