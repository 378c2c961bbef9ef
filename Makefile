# The two quick-start commands. Both install missing system packages first (.ci/install-deps,
# idempotent; uses sudo when not root).
#   make render   build (release) and render the default scene to vkphong.png
#   make test     run the whole test suite on lavapipe, with validation, under Xvfb
.PHONY: render test deps docs

deps:
	./.ci/install-deps

render: deps
	cargo run --release -- render --out vkphong.png

test: deps
	VKPHONG_REQUIRE_DISPLAY=1 xvfb-run -a -s "-screen 0 2560x1600x24" cargo test

# Regenerates the pictures in README.md and docs/tour.md with vkphong itself
# (tests/figures.rs fails when a checked-in picture no longer matches a fresh render).
FIGURES = terms shading normal-matrix views
docs: deps
	for figure in $(FIGURES); do cargo run --release -- figure $$figure --out docs/$$figure.png || exit 1; done
