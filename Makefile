# The two quick-start commands (README): `make demo` and `make test`. Both install missing
# Debian packages and configure with the CMake preset "release"; `make demo` then builds only
# the `shade` CLI (the first picture waits for one target), `make test` everything.
PRESET ?= release
BUILD  := build/$(PRESET)
SCENE  ?= scenes/teapot.json
OUT    ?= out/teapot.png
JOBS   ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps configure build cli demo test bench gallery clean

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) >/dev/null

build: configure
	@cmake --build --preset $(PRESET) -j $(JOBS)

cli: configure
	@cmake --build --preset $(PRESET) -j $(JOBS) --target shade_cli

demo: cli
	@mkdir -p $(dir $(OUT))
	@$(BUILD)/shade render $(SCENE) -o $(OUT)
	@echo "$(abspath $(OUT))"

test: build
	@ctest --preset $(PRESET) -j $(JOBS)

gallery: build
	@scripts/gallery.sh $(BUILD)/shade
	@scripts/viewer-screenshot.sh $(BUILD)/shade

bench: build
	@$(BUILD)/bench/shade_bench

clean:
	@rm -rf build out
