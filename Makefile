# The two quick-start commands. Both install missing system packages first (.ci/install-deps,
# idempotent; uses sudo when not root).
#   make render   build (release) and render the default scene to vkphong.png
#   make test     run the whole test suite on lavapipe, with validation, under Xvfb (window
#                 tests included; the Wayland ones start their own headless weston)
#   make bench    vkphong bench (Vulkan, lavapipe), then the OpenGL reference (llvmpipe):
#                 both tables from one session on one machine; takes minutes
.PHONY: render test deps docs bench spirv

# Extra cargo flags for render and test: .ci/run passes --locked (Cargo.lock as committed).
CARGO_FLAGS ?=

deps:
	./.ci/install-deps

render: deps
	cargo run --release $(CARGO_FLAGS) -- render --out vkphong.png

# The window tests are #[ignore]d so that a plain `cargo test` without a display lists them
# as ignored; here they run (--include-ignored). --release: the tests reuse every dependency
# `make render` built (vkphong itself keeps debug assertions there, see Cargo.toml). The tests
# pin lavapipe themselves (tests/common: VKPHONG_DEVICE, default llvmpipe) and keep their
# cache under target/.
test: deps
	VKPHONG_DEVICE=llvmpipe xvfb-run -a -s "-screen 0 2560x1600x24" cargo test --release $(CARGO_FLAGS) -- --include-ignored

# Compiles shaders/ with glslc into shaders/spirv/ again and rewrites its manifest: the SPIR-V a
# build with no shader compiler embeds (build.rs). tests/commands/spirv.rs fails after a shader
# edit until this has run; review the diff and commit it with the edit.
spirv: deps
	VKPHONG_UPDATE_SPIRV=1 cargo test --release --test commands spirv::

# Regenerates the pictures in README.md and docs/tour.md with vkphong itself
# (tests/figures.rs fails when a checked-in picture no longer matches a fresh render).
FIGURES = terms shading normal-matrix views
docs: deps
	for figure in $(FIGURES); do cargo run --release -- figure $$figure --out docs/$$figure.png || exit 1; done

# One session, one machine: `vkphong bench` first (every scene, readback, PNG encode, cold
# start, a 30-frame animation), then benches/opengl.rs, the same scenes in OpenGL 3.3 on
# llvmpipe. VKPHONG_BENCH_FRAMES / VKPHONG_BENCH_SIZE tune the second (see its doc comment).
bench: deps
	cargo run --release -- bench --cold-start --animation 30
	cargo bench --bench opengl

# The deliberate mistakes of tests/mistakes/ (one patch each; tests/MISTAKES.md lists them):
# each applied to a scratch copy of the working tree under target/mistakes/, the tests said
# to catch it run, caught / not caught printed per mistake; fails if one is not caught. Not
# part of `make test`: it rebuilds vkphong once per mistake (an incremental build, 10-25 s
# each on 2 cores after `make test`, then the tests). `./.ci/mistakes run NAME...` runs some, `./.ci/mistakes check`
# checks the patches without building (a test in tests/commands/mistakes.rs runs it).
.PHONY: mistakes
mistakes: deps
	./.ci/mistakes run

# The course as a web book (book/): book/build.py generates its pages from docs/learn.md,
# docs/tour.md, examples/0N-*.rs and exercises/ at each build, and mdBook (the version
# .ci/install-book pins, with KaTeX shipped in the book) renders them.
#   make book        writes target/book/ (target/book/index.html works offline)
#   make book-check  builds it, then loads every page in headless Chromium (book/check.py):
#                    script errors, links and anchors, images, equations, stages, search
# Apart from `make test`: they install mdBook, Chromium and KaTeX (.ci/install-book). Debian's
# python3, which has the python3-pygments and python3-selenium that .ci/install-book installs.
BOOK_PYTHON ?= /usr/bin/python3
BOOK_SITE_URL ?= /
.PHONY: book book-check
book:
	./.ci/install-book
	$(BOOK_PYTHON) book/build.py --mdbook "$${CARGO_HOME:-$$HOME/.cargo}/bin/mdbook" --site-url "$(BOOK_SITE_URL)"

book-check: book
	$(BOOK_PYTHON) book/check.py
