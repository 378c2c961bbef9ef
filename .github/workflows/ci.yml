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
