#!/usr/bin/env bash
# scripts/setup.sh — the README's two set-up commands.
#
#   bash scripts/setup.sh run [JOB.json]   install what is missing, build the CLI,
#                                          run JOB (default configs/paper_fig3.json)
#                                          into out/<job name>/
#   bash scripts/setup.sh test             install what is missing, build
#                                          everything, run the test suite (ctest)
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
)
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
TXT
}

# Remember where the user called us from (for a relative JOB path), then work
# from the repository root whatever the current directory is.
readonly CALLER_DIR=$PWD
REPO_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
readonly REPO_ROOT
cd "$REPO_ROOT"

jobs_count() { nproc 2>/dev/null || getconf _NPROCESSORS_ONLN 2>/dev/null || echo 2; }

install_missing_packages() {
  if ! command -v dpkg-query >/dev/null 2>&1; then
    say "dpkg-query not found: not a Debian system, so nothing is installed."
    say "Install the equivalents of these yourself if the build fails: ${PACKAGES[*]}"
    return 0
  fi
  STEP="checking the Debian packages"
  local missing=() pkg status
  for pkg in "${PACKAGES[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
    [ "$status" = "install ok installed" ] || missing+=("$pkg")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    say "all ${#PACKAGES[@]} required Debian packages are installed"
    return 0
  fi
  say "missing Debian packages: ${missing[*]}"

  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 ||
      die "not root and sudo is not installed; as root run: apt-get update && apt-get install -y ${missing[*]}"
    # Without a terminal (CI) sudo must not wait for a password prompt.
    if [ -t 0 ]; then sudo=(sudo); else sudo=(sudo -n); fi
  fi
  STEP="installing Debian packages"
  say "running apt-get update"
  "${sudo[@]}" apt-get update
  say "installing: ${missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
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

main() {
  [ $# -ge 1 ] || { usage >&2; exit 2; }
  local mode=$1
  shift
  case $mode in
    run)
      [ $# -le 1 ] || { usage >&2; exit 2; }
      mode_run "$@" ;;
    test) mode_test "$@" ;;
    -h | --help | help) usage ;;
    *) usage >&2; exit 2 ;;
  esac
}

main "$@"
