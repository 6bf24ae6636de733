# Sourced by the scripts: where cargo puts its builds, from `cargo metadata` (so
# CARGO_TARGET_DIR, a .cargo/config.toml's build.target-dir or a workspace elsewhere are
# followed, never assumed to be ./target).
#
#   . scripts/target-dir.sh; BIN=$(sfsl_target_dir)/release/sfsl
sfsl_target_dir() {
  cargo metadata --format-version 1 --no-deps --quiet \
    | grep -o '"target_directory":"[^"]*"' \
    | sed -e 's/^"target_directory":"//' -e 's/"$//'
}
