#!/usr/bin/env bash
# scripts/setup.sh — the README's two set-up commands.
#
#   bash scripts/setup.sh run [JOB.json]   install what is missing, build the CLI,
#                                          run JOB (default configs/paper_fig3.json)
#                                          into out/<job name>/
#   bash scripts/setup.sh test             install what is missing, build
#                                          everything, run the test suite (ctest)
#   bash scripts/setup.sh sanitize         build the CLI, its tests and the fuzz
#                                          targets with clang, ASan and UBSan in
#                                          build-sanitize/, run the CLI and libsim
#                                          tests there
#   bash scripts/setup.sh fuzz [SECONDS]   run each fuzz target (fuzz/) for
#                                          SECONDS (default 30) from the seed
#                                          corpora; crashes go to build-sanitize/fuzz/
#   bash scripts/setup.sh tsan             the threaded tests under ThreadSanitizer
#                                          (clang, LLVM's OpenMP with Archer) in
#                                          build-tsan/
#
# Works from a clean clone on a fresh Debian 12: the compiler, CMake and every
# library come from Debian packages, installed with apt-get only when missing
# (through sudo when not run as root). Nothing else is downloaded.
set -euo pipefail

# Debian packages the build, the tests and the plots need (see README.md,
# "Dependencies and why").
readonly PACKAGES=(
  build-essential cmake pkg-config
  libsundials-dev libceres-dev libeigen3-dev libgoogle-glog-dev
  libboost-dev librandom123-dev
  nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox python3 python3-numpy python3-scipy
  libopenmpi-dev openmpi-bin
  python3-dev pybind11-dev python3-pybind11 python3-pandas python3-pytest python3-matplotlib python3-jsonschema
)
# Only for the sanitize, fuzz and tsan modes: clang with libFuzzer and the
# sanitizer runtimes, and LLVM's OpenMP runtime (whose Archer tool tells
# ThreadSanitizer about OpenMP's synchronisation; GCC's libgomp cannot).
readonly SANITIZER_PACKAGES=(clang libclang-rt-14-dev libomp-14-dev)
# The part of the suite that runs under the sanitizers (in CI too): every
# test executable but the long identification ones (identify_tests and the
# reference corpora: ~14 min of test time under ASan on 2 cores; run them
# with `ctest --test-dir build-sanitize` after this mode, fuzz/README.md).
readonly SANITIZED_TESTS=(stickslip libsim_tests estimation_tests uq_tests optimize_tests
                          optimize_job_tests optimize_identify_tests cli_tests
                          cli_hardening_tests cli_identify_tests)
# Under mpirun (when the build has MPI): ASan and UBSan, without the leak
# check, since Open MPI keeps allocations of the plugins it unloads at
# MPI_Finalize, which LeakSanitizer reports as leaks of unknown modules.
readonly SANITIZED_MPI_TESTS=(cli_mpi_tests)
readonly FUZZ_TARGETS=(job_parser_fuzzer csv_reader_fuzzer result_writer_fuzzer)
readonly DEFAULT_JOB=configs/paper_fig3.json

say() { printf '[setup] %s\n' "$*"; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

# What is being done, for the one-line report when a step fails (empty while
# the arguments are read: usage errors speak for themselves).
STEP=""
on_exit() {
  local status=$?
  if [ "$status" -ne 0 ] && [ -n "$STEP" ]; then
    say "FAILED while $STEP (exit status $status)" >&2
  fi
}
trap on_exit EXIT

usage() {
  cat <<'TXT'
usage: bash scripts/setup.sh run [JOB.json]   build, then run JOB (default configs/paper_fig3.json)
       bash scripts/setup.sh test             build everything, then run the test suite
       bash scripts/setup.sh sanitize         the CLI and libsim tests under ASan + UBSan (clang)
       bash scripts/setup.sh fuzz [SECONDS]   each fuzz target for SECONDS (default 30)
       bash scripts/setup.sh tsan             the threaded tests under ThreadSanitizer
TXT
}

# Remember where the user called us from (for a relative JOB path), then work
# from the repository root whatever the current directory is.
readonly CALLER_DIR=$PWD
REPO_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
readonly REPO_ROOT
cd "$REPO_ROOT"

jobs_count() { nproc 2>/dev/null || getconf _NPROCESSORS_ONLN 2>/dev/null || echo 2; }

# Runs a command as root: directly when root, else through sudo (without a
# terminal, as in CI, sudo must not wait for a password prompt).
as_root() {
  if [ "$(id -u)" -eq 0 ]; then
    "$@"
  elif [ -t 0 ]; then
    sudo "$@"
  else
    sudo -n "$@"
  fi
}

install_missing_packages() {  # install_missing_packages [EXTRA_PACKAGE...]
  local wanted=("${PACKAGES[@]}" "$@")
  if ! command -v dpkg-query >/dev/null 2>&1; then
    say "dpkg-query not found: not a Debian system, so nothing is installed."
    say "Install the equivalents of these yourself if the build fails: ${wanted[*]}"
    return 0
  fi
  STEP="checking the Debian packages"
  local missing=() pkg status
  for pkg in "${wanted[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
    [ "$status" = "install ok installed" ] || missing+=("$pkg")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    say "all ${#wanted[@]} required Debian packages are installed"
    return 0
  fi
  say "missing Debian packages: ${missing[*]}"

  if [ "$(id -u)" -ne 0 ] && ! command -v sudo >/dev/null 2>&1; then
    die "not root and sudo is not installed; as root run: apt-get update && apt-get install -y ${missing[*]}"
  fi
  STEP="installing Debian packages"
  say "running apt-get update"
  as_root apt-get update
  say "installing: ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
  say "packages installed"
}

configure() {
  # Same cache for both modes (tests and benches on, the defaults), so that
  # switching between "run" and "test" never reconfigures from scratch.
  STEP="configuring with CMake"
  say "configuring (Release) in build/"
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
}

# A CMake cache entry of build/ (empty if unset).
cache_value() { sed -n "s/^$1:[A-Z]*=//p" build/CMakeCache.txt; }

# The Python package (python/, README "Python"): `cmake --install` of its
# component puts it where Debian's python3 finds packages a local
# administrator installs (/usr/local/lib/python3.X/dist-packages). A python3
# first on PATH that is another interpreter of the same version and ABI
# (pyenv's, say) gets a .pth file in its own site-packages naming that
# directory and Debian's dist-packages (numpy, pandas, matplotlib), after
# its own packages; one of another version is told to use /usr/bin/python3.
# Either way `python3 -c "import stickslip"` is checked before this returns.
check_python_configured() {
  if [ -z "$(cache_value STICKSLIP_PYTHON_INSTALL_DIR)" ]; then
    die "the Python package was not configured (pybind11 or numpy missing, or -DSTICKSLIP_PYTHON=OFF: see CMake's output above)"
  fi
}

install_python_package() {
  check_python_configured
  local python site
  python=$(cache_value Python3_EXECUTABLE)
  site=$(cache_value CMAKE_INSTALL_PREFIX)/$(cache_value STICKSLIP_PYTHON_INSTALL_DIR)
  STEP="installing the Python package into $site"
  as_root cmake --install build --component python >/dev/null
  STEP="checking the installed Python package"
  local found
  found=$(cd / && "$python" -c 'import stickslip; print(stickslip.__file__)') ||
    die "$python cannot import the installed package from $site"
  say "Python package installed: $(dirname "$found") (for $python)"

  local path_python
  path_python=$(command -v python3 || true)
  [ -n "$path_python" ] || return 0
  local ours theirs
  ours=$("$python" -c 'import sys, sysconfig; print(sys.prefix, sysconfig.get_config_var("EXT_SUFFIX"))')
  theirs=$(python3 -c 'import sys, sysconfig; print(sys.prefix, sysconfig.get_config_var("EXT_SUFFIX"))' 2>/dev/null || true)
  if [ "$theirs" != "$ours" ]; then
    if [ "${theirs#* }" != "${ours#* }" ]; then
      say "note: python3 on PATH ($path_python: ${theirs:-not runnable}) is not the version the package is built for; use $python (or a venv: $python -m venv --system-site-packages --without-pip ENV)"
      return 0
    fi
    # The same version and ABI, another installation: point it at Debian's site directories.
    local their_site pth
    their_site=$(python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
    pth=$their_site/stickslip-debian-site.pth
    STEP="writing $pth"
    {
      echo "# Written by stickslip's scripts/setup.sh: Debian's python3 site directories"
      echo "# (the stickslip package, python3-numpy, python3-pandas, python3-matplotlib),"
      echo "# searched after this interpreter's own packages."
      echo "$site"
      "$python" -c 'import sysconfig; print(sysconfig.get_path("purelib", "deb_system"))' 2>/dev/null ||
        echo /usr/lib/python3/dist-packages
    } > "$pth.tmp" && mv "$pth.tmp" "$pth" ||
      die "cannot write $pth (python3 on PATH is $path_python; use $python instead)"
    say "python3 on PATH ($path_python) finds the package through $pth"
  fi
  STEP="checking python3 on PATH"
  (cd / && python3 -c 'import stickslip, numpy') ||
    die "python3 on PATH ($path_python) cannot import stickslip and numpy"
}

build() {  # build [TARGET]
  local j
  j=$(jobs_count)
  STEP="building"
  if [ $# -gt 0 ]; then
    say "building target $1 with $j jobs"
    cmake --build build -j"$j" --target "$1"
  else
    say "building everything (library, CLI, tests, benches) with $j jobs"
    cmake --build build -j"$j"
  fi
}

mode_run() {
  local job=${1:-$DEFAULT_JOB}
  # A relative path is taken from where the user stood, else from the repo root.
  if [ -f "$CALLER_DIR/$job" ] && [[ $job != /* ]]; then
    job=$CALLER_DIR/$job
  fi
  [ -f "$job" ] || die "job file not found: $job"
  local stem out
  stem=$(basename "$job")
  stem=${stem%.json}
  out=out/$stem

  install_missing_packages
  configure
  build stickslip
  check_python_configured
  build stickslip_python
  install_python_package
  STEP="running the job $job"
  say "running: build/cli/stickslip run $job --out $out"
  build/cli/stickslip run "$job" --out "$out"

  say "done. Result: $REPO_ROOT/$out/result.json"
  local png found=0
  while IFS= read -r png; do
    say "plot:   $REPO_ROOT/$png"
    found=1
  done < <(find "$out" -maxdepth 1 -name '*.png' | sort)
  [ "$found" -eq 1 ] || say "no PNG was written in $out (is gnuplot installed?)"
}

mode_test() {
  [ $# -eq 0 ] || die "'test' takes no argument (got: $*)"
  install_missing_packages
  configure
  build
  install_python_package
  STEP="running the tests"
  say "running: ctest --test-dir build --output-on-failure -j2"
  local status=0
  ctest --test-dir build --output-on-failure -j2 || status=$?
  if [ "$status" -eq 0 ]; then
    say "all tests passed"
  else
    say "some tests FAILED (see the ctest output above)"
  fi
  return "$status"
}

# The clang build with ASan + UBSan and fuzzer instrumentation: the fuzz
# targets and, linked the same way, the sanitized tests (one build for both).
configure_sanitize() {
  STEP="configuring the sanitizer build (clang, ASan + UBSan)"
  say "configuring (clang, ASan + UBSan, fuzz targets) in build-sanitize/"
  CC=clang CXX=clang++ cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSTICKSLIP_FUZZ=ON -DSTICKSLIP_BUILD_BENCH=OFF -DSTICKSLIP_PYTHON=OFF
}

build_in() {  # build_in DIR TARGET...
  local dir=$1 j
  shift
  j=$(jobs_count)
  STEP="building $* in $dir"
  say "building in $dir with $j jobs: $*"
  cmake --build "$dir" -j"$j" --target "$@"
}

# Sanitizer reports end the test (halt_on_error), with stacks.
export_sanitizer_options() {
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
}

mode_sanitize() {
  [ $# -eq 0 ] || die "'sanitize' takes no argument (got: $*)"
  install_missing_packages "${SANITIZER_PACKAGES[@]}"
  configure_sanitize
  local mpi_tests=()
  # cli_mpi_tests exists when CMake found MPI.
  local targets
  targets=$(cmake --build build-sanitize --target help)
  if grep -q '\bcli_mpi_tests\b' <<<"$targets"; then
    mpi_tests=("${SANITIZED_MPI_TESTS[@]}")
  fi
  build_in build-sanitize "${SANITIZED_TESTS[@]}" "${mpi_tests[@]}" "${FUZZ_TARGETS[@]}"
  export_sanitizer_options
  STEP="running the tests under ASan + UBSan"
  local regex
  regex=$(ctest_regex_for "${SANITIZED_TESTS[@]}")
  say "running: ctest --test-dir build-sanitize -L '$regex' (ASan + UBSan)"
  ctest --test-dir build-sanitize --output-on-failure -j2 -L "$regex"
  if [ ${#mpi_tests[@]} -gt 0 ]; then
    STEP="running the MPI tests under ASan + UBSan"
    regex=$(ctest_regex_for "${mpi_tests[@]}")
    say "running: ctest --test-dir build-sanitize -L '$regex' (ASan + UBSan, no leak check)"
    ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
      ctest --test-dir build-sanitize --output-on-failure -j2 -L "$regex"
  fi
  say "the sanitized tests passed"
}

# ctest labels are the test executables' names (tests/CMakeLists.txt).
ctest_regex_for() {
  local names=() t
  for t in "$@"; do [ "$t" = stickslip ] || names+=("$t"); done
  local IFS='|'
  printf '^(%s)$' "${names[*]}"
}

mode_fuzz() {
  [ $# -le 1 ] || die "'fuzz' takes at most one argument, the seconds per target (got: $*)"
  local seconds=${1:-30}
  [[ $seconds =~ ^[0-9]+$ ]] && [ "$seconds" -ge 1 ] || die "fuzz: SECONDS must be a positive integer (got: $seconds)"
  install_missing_packages "${SANITIZER_PACKAGES[@]}"
  configure_sanitize
  build_in build-sanitize "${FUZZ_TARGETS[@]}"
  export_sanitizer_options
  local work=build-sanitize/fuzz target corpus
  for target in "${FUZZ_TARGETS[@]}"; do
    corpus=$work/corpus/$target
    mkdir -p "$corpus" "$work/crashes/$target"
    seed_corpus "$target" "$corpus"
    STEP="fuzzing $target for $seconds s"
    say "fuzzing $target for $seconds s (corpus $corpus)"
    local status=0
    build-sanitize/fuzz/"$target" "$corpus" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$work/crashes/$target/" $(fuzz_dict "$target") \
      > "$work/$target.log" 2>&1 || status=$?
    grep -E '^(#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb|SUMMARY|Test unit written)' \
      "$work/$target.log" || true
    # libFuzzer exits non-zero on a crash, leak, timeout or out-of-memory,
    # and leaves the input in crashes/.
    if [ "$status" -ne 0 ]; then
      tail -n 40 "$work/$target.log" >&2
      die "$target found a failure (exit $status); input in $work/crashes/$target/, log $work/$target.log"
    fi
  done
  say "no fuzz target found a failure"
}

fuzz_dict() {
  case $1 in
    job_parser_fuzzer) printf -- '-dict=fuzz/job.dict' ;;
    csv_reader_fuzzer) printf -- '-dict=fuzz/csv.dict' ;;
  esac
}

# Seeds: the shipped jobs (configs/) and data (data/), in the form each
# target reads (the CSV target's first byte chooses the columns).
seed_corpus() {  # seed_corpus TARGET DIR
  local target=$1 dir=$2 f
  case $target in
    job_parser_fuzzer) cp configs/*.json "$dir"/ ;;
    csv_reader_fuzzer)
      for f in data/*.csv; do
        { printf '\x3f'; head -c 4000 "$f"; } > "$dir/seed_$(basename "$f")"
      done ;;
    result_writer_fuzzer)
      for f in configs/*.json; do head -c 512 "$f" > "$dir/seed_$(basename "$f")"; done ;;
  esac
}

mode_tsan() {
  [ $# -eq 0 ] || die "'tsan' takes no argument (got: $*)"
  install_missing_packages "${SANITIZER_PACKAGES[@]}"
  STEP="configuring the ThreadSanitizer build"
  say "configuring (clang, TSan, LLVM OpenMP) in build-tsan/"
  CC=clang CXX=clang++ cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSTICKSLIP_SANITIZE=thread -DSTICKSLIP_BUILD_BENCH=OFF -DSTICKSLIP_PYTHON=OFF
  local tests=(stickslip libsim_tests estimation_tests uq_tests optimize_tests cli_tests
               cli_hardening_tests)
  build_in build-tsan "${tests[@]}"
  # Our code is built with clang's -fopenmp, i.e. LLVM's libomp, whose
  # Archer tool tells TSan about OpenMP's barriers, locks and tasks. Neither
  # libomp itself nor Debian's libceres (which brings GCC's libgomp) is
  # instrumented: their own accesses are not checked
  # (ignore_noninstrumented_modules), ours all are.
  local archer
  archer=$(find /usr/lib/llvm-*/lib -name 'libarcher.so' 2>/dev/null | head -n 1)
  [ -n "$archer" ] || die "libarcher.so not found (package libomp-14-dev)"
  export OMP_TOOL_LIBRARIES=$archer
  export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:ignore_noninstrumented_modules=1:second_deadlock_stack=1}
  STEP="running the threaded tests under TSan"
  ctest --test-dir build-tsan --output-on-failure -j2 -L "$(ctest_regex_for "${tests[@]}")"
  say "the tests passed under TSan"
}

main() {
  [ $# -ge 1 ] || { usage >&2; exit 2; }
  local mode=$1
  shift
  case $mode in
    run)
      [ $# -le 1 ] || { usage >&2; exit 2; }
      mode_run "$@" ;;
    test) mode_test "$@" ;;
    sanitize) mode_sanitize "$@" ;;
    fuzz) mode_fuzz "$@" ;;
    tsan) mode_tsan "$@" ;;
    -h | --help | help) usage ;;
    *) usage >&2; exit 2 ;;
  esac
}

main "$@"
