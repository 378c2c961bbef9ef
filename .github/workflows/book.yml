# The course as a web book on GitHub Pages: on a push to main, `make book-check` builds the
# book and checks every page in headless Chromium (a failure deploys nothing), then the book
# is built once more for the site's address (only its 404 page differs) and deployed.
name: book
on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 30
    steps:
      - name: Base tools
        run: |
          apt-get update -q
          DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            ca-certificates curl git build-essential make
      - uses: actions/checkout@v4
      - name: Rust (stable, for cargo install mdbook)
        run: |
          curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs |
            sh -s -- -y --profile minimal
          echo "$HOME/.cargo/bin" >> "$GITHUB_PATH"
      - name: mdBook from the cache (.ci/install-book builds it when the pinned version changes)
        uses: actions/cache@v4
        with:
          path: ~/.cargo/bin/mdbook
          key: mdbook-${{ hashFiles('.ci/install-book') }}
      - name: Build and check the book
        run: make book-check
      - name: Build it for the site's address
        run: make book BOOK_SITE_URL=/${{ github.event.repository.name }}/
      - uses: actions/upload-pages-artifact@v3
        with:
          path: target/book

  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
