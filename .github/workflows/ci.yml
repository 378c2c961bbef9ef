# The same checks as .ci/run (fmt, clippy, the README's test command), on a fresh Debian 12
# container as root, as the project's own CI runs them: a fork gets them on every push.
name: ci
on:
  push:
  pull_request:

jobs:
  ci:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 90
    steps:
      - name: Base tools
        run: |
          apt-get update -q
          DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            ca-certificates curl git build-essential
      - uses: actions/checkout@v4
      - name: Rust (stable, with rustfmt and clippy)
        run: |
          curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs |
            sh -s -- -y --profile minimal --component rustfmt,clippy
          echo "$HOME/.cargo/bin" >> "$GITHUB_PATH"
      - name: .ci/run
        run: CI=true bash .ci/run

  # Windows and macOS: compile checks of the library, the binary and the examples (the tests
  # need lavapipe and Xvfb, which are Linux's). What runs on them is the README's claim:
  # it builds there; it is not tested there.
  other-platforms:
    strategy:
      fail-fast: false
      matrix:
        os: [windows-latest, macos-latest]
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - name: cargo check (lib, bins, examples)
        run: cargo check --release --locked --lib --bins --examples

  # The oldest Rust that vkphong supports (Cargo.toml's rust-version) builds every target.
  msrv:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 60
    steps:
      - name: Base tools
        run: |
          apt-get update -q
          DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            ca-certificates curl git build-essential glslc
      - uses: actions/checkout@v4
      - name: Rust at the MSRV
        run: |
          msrv=$(sed -n 's/^rust-version = "\(.*\)"/\1/p' Cargo.toml)
          curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs |
            sh -s -- -y --profile minimal --default-toolchain "$msrv"
          echo "$HOME/.cargo/bin" >> "$GITHUB_PATH"
      - name: cargo check at the MSRV (default features, then the offscreen library alone)
        run: |
          cargo check --release --locked --all-targets
          cargo check --release --locked --no-default-features --all-targets
