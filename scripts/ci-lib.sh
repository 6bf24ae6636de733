# shellcheck shell=bash
# What the end-to-end scripts share: a missing tool is a failure under CI (a step that
# passes by skipping checks nothing) and a visible skip elsewhere.
#   missing NAME "what is missing"   # exits 1 under CI, 0 with a SKIPPED line elsewhere
under_ci() {
  case "${CI:-}" in
    "" | 0 | false) return 1 ;;
    *) return 0 ;;
  esac
}

missing() {
  local who=$1
  shift
  if under_ci; then
    echo "$who: FAILED: $* (CI needs it; .ci/run installs it)" >&2
    exit 1
  fi
  echo "$who: SKIPPED: $* (under CI this step fails)"
  exit 0
}
