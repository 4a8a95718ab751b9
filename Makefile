# inhand — the two set-up commands of the README:
#   make demo   build, plan and run a closed-loop session that writes recordings/<name>.rrd and .mcap
#   make test   build and run the test suite
# Both install what they need first (Debian packages when run as root; otherwise they print the
# exact command to run).

DEBIAN_PACKAGES := libopencv-dev clang libclang-dev fonts-dejavu-core
CARGO ?= cargo
SCENARIO ?= scenarios/paper_hammer.toml
NAME = $(basename $(notdir $(SCENARIO)))

.PHONY: demo test deps bench eval

deps:
	@missing=""; for p in $(DEBIAN_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
		if [ "$$(id -u)" = 0 ]; then \
			echo "installing:$$missing"; \
			apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
		else \
			echo "missing Debian packages; run: sudo apt-get install -y$$missing" >&2; exit 1; \
		fi; \
	fi
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust 1.95 (rustup)" >&2; exit 1; }

demo: deps
	$(CARGO) build   # cargo's progress shows while the first build runs; the runs below are quiet
	$(CARGO) run --quiet -- plan --scenario $(SCENARIO)
	$(CARGO) run --quiet -- run --scenario $(SCENARIO) --rrd recordings/$(NAME).rrd --mcap recordings/$(NAME).mcap
	@echo "view it: rerun recordings/$(NAME).rrd   (pip install rerun-sdk==0.36.3); replay it: cargo run -- replay recordings/$(NAME).mcap"

test: deps
	$(CARGO) test --no-fail-fast
	$(CARGO) test --benches --no-fail-fast   # each benchmark once, so none rots

bench: deps
	$(CARGO) bench

eval: deps
	$(CARGO) run --release --quiet -- eval --out out/eval
