# inhand — the two set-up commands of the README:
#   make demo   build and run the main job
#   make test   build and run the test suite
# Both install what they need first (Debian packages when run as root; otherwise they print the
# exact command to run).

DEBIAN_PACKAGES := libopencv-dev clang libclang-dev
CARGO ?= cargo
SCENARIO ?= scenarios/paper_hammer.toml

.PHONY: demo test deps bench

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
	$(CARGO) run --quiet -- plan --scenario $(SCENARIO)

test: deps
	$(CARGO) test --no-fail-fast

bench: deps
	$(CARGO) bench
