# meshlab-featreg: set-up, build, tests, demo. Everything goes into this folder (.venv, .cache,
# build, out); system packages are installed by scripts/install_system_deps.sh when run as root.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
BUILD := build
MESHLAB_SRC_DIR = $(shell $(PYTHON) scripts/fetch_meshlab_headers.py)

.PHONY: setup system-deps venv headers meshes build install meshlab-plugin test test-core test-python test-sanitize gui-test demo bench bench-batch clean

## setup: everything the project needs, into .venv (Debian packages too when run as root)
setup: system-deps venv headers meshes install

system-deps:
	@bash scripts/install_system_deps.sh

venv: $(VENV)/.deps-stamp
$(VENV)/.deps-stamp: requirements-dev.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements-dev.txt
	touch $@

headers:
	@$(PYTHON) scripts/fetch_meshlab_headers.py >/dev/null

meshes:
	@bash sample_meshes/fetch_registry_meshes.sh

## install: build the double (pymeshlab) plugin and install the package into .venv; its
## dependencies and those of the [cluster] extra (distributed) come from requirements-dev.txt
install: venv headers
	FEATREG_BUILD_DIR=$(CURDIR)/$(BUILD)/double $(PY) -m pip install -q --no-build-isolation --no-deps .
	@$(PY) -c "import distributed" 2>/dev/null || { echo "distributed is missing from $(VENV): $(PY) -m pip install -r requirements-dev.txt"; exit 1; }

## build: core unit tests and both plugin variants
build: install meshlab-plugin
	cmake --build $(BUILD)/double

## meshlab-plugin: the float variant for MeshLab 2025.07 desktop, copied to dist/meshlab-desktop/
meshlab-plugin: headers
	cmake -S filters -B $(BUILD)/float -G Ninja -DCMAKE_BUILD_TYPE=Release -DFEATREG_PRECISION=float \
	  -DFEATREG_TESTS=OFF -DMESHLAB_SRC=$(MESHLAB_SRC_DIR) >/dev/null
	cmake --build $(BUILD)/float
	mkdir -p dist/meshlab-desktop && cp $(BUILD)/float/libfilter_featreg.so dist/meshlab-desktop/

## test: set up everything, then run the C++ unit tests, the pytest suite, the GUI test and the
## sanitizer run
test: setup build test-core test-python gui-test test-sanitize
	@if [ -f out/gui/SKIPPED ]; then cat out/gui/SKIPPED; fi

test-core:
	cd $(BUILD)/double && ctest --output-on-failure --no-tests=error

test-python:
	FEATREG_FLOAT_PLUGIN=$(CURDIR)/dist/meshlab-desktop/libfilter_featreg.so $(VENV)/bin/pytest -q tests

## test-sanitize: the core, its unit tests and the double plugin built with AddressSanitizer and
## UndefinedBehaviorSanitizer in $(BUILD)/sanitize (not installed); runs the unit tests, then the
## pymeshlab stage, bad-input and failure-loop tests with that plugin and the ASan runtime preloaded
## into Python (and into the child processes the tests start). Any report fails the run.
SAN_BUILD := $(BUILD)/sanitize
SAN_PLUGIN := $(CURDIR)/$(SAN_BUILD)/libfilter_featreg.so
PYMESHLAB_COMMON_LIB = $(shell $(PY) -c "import importlib.util as u, pathlib as p; \
  print(p.Path(u.find_spec('pymeshlab').origin).parent / 'lib' / 'libmeshlab-common.so')")
# The stage, cut-mesh, orientation, coarse-tessellation and bad-input tests, the two that call
# failing filters and loads in a row in one process, the failure loop of the all-stages filter,
# the meshes that pymeshlab's add_mesh copied and the unstitched patches. Override on the command line for others: make test-sanitize SAN_TESTS=tests/x.py
SAN_TESTS := tests/test_stage1_feature_weights.py tests/test_stage2_raw_regions.py \
  tests/test_stage3_smooth_regions.py tests/test_stage4_feature_curves.py tests/test_all_stages.py \
  tests/test_bad_input.py tests/test_cut_mesh.py tests/test_orientation.py \
  tests/test_coarse_tessellation.py::test_stage1_tells_a_coarse_cad_tessellation \
  tests/test_coarse_tessellation.py::test_a_faceted_cylinder_gives_one_ridge_on_each_rim \
  tests/test_coarse_tessellation.py::test_a_finely_faceted_cylinder_gives_its_rims_not_its_seams \
  tests/test_coarse_tessellation.py::test_long_flat_facets_under_a_fine_dome_are_coarse_by_their_area \
  tests/test_api.py::test_bad_arguments_raise_value_errors_naming_them \
  tests/test_api.py::test_a_failed_load_leaves_the_working_folder_and_later_relative_paths_work \
  "tests/test_failed_filter_loop.py::test_no_crash_after_failed_filter[compute_feature_regions_and_curves]" \
  tests/test_copied_mesh.py tests/test_mesh_repair.py::test_stage_one_reports_unstitched_patches
# Leak checks off: Qt and MeshLab keep their allocations until exit, which would swamp ours.
SAN_ASAN_OPTIONS := detect_leaks=0:abort_on_error=1:halt_on_error=1
SAN_UBSAN_OPTIONS := print_stacktrace=1:halt_on_error=1
# The ASan runtime first in the process; libstdc++ with it, or ASan cannot intercept the C++
# exceptions that pymeshlab throws (a CHECK failure on the first PyMeshLabException).
SAN_PRELOAD = $(shell $(CXX) -print-file-name=libasan.so) \
  $(realpath $(shell $(CXX) -print-file-name=libstdc++.so))
SAN_ENV := ASAN_OPTIONS=$(SAN_ASAN_OPTIONS) UBSAN_OPTIONS=$(SAN_UBSAN_OPTIONS)
# --capture=sys: a report from the pytest process itself reaches the terminal before the abort
# (fd-level capture would lose it); the child processes' reports come back in the failed tests.
test-sanitize: install headers
	cmake -S filters -B $(SAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFEATREG_SANITIZE=ON \
	  -DFEATREG_PRECISION=double -DMESHLAB_SRC=$(MESHLAB_SRC_DIR) \
	  -DMESHLAB_COMMON_LIB=$(PYMESHLAB_COMMON_LIB) >/dev/null
	cmake --build $(SAN_BUILD)
	cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure --no-tests=error
	LD_PRELOAD="$(SAN_PRELOAD)" $(SAN_ENV) MESHLAB_FEATREG_PLUGIN=$(SAN_PLUGIN) $(VENV)/bin/pytest -q --capture=sys -p no:cacheprovider $(SAN_TESTS)

## gui-test: the filters in the real MeshLab 2025.07 desktop program (Debian sid root in
## .cache/gui-root, Xvfb); screenshots in out/gui. GUI_DOCS=docs/images also refreshes the
## README's screenshots. Skipped (with the reason) when not root or without debootstrap, never in CI.
gui-test: install meshlab-plugin meshes
	bash tests/gui/run.sh $(if $(GUI_DOCS),--docs $(GUI_DOCS))

## demo: the four stages (both kinds) on a sample mesh; writes out/demo/*.ply, *.obj and a PNG picture
demo: setup
	$(PY) -m meshlab_featreg.demo --out out/demo

## bench: stage timings as ratios to MeshLab's discrete curvature filter
bench: setup
	$(PY) benchmarks/bench_stages.py

## bench-batch: meshes per minute of 'batch' locally and on a Dask cluster of 1 and 2 workers
bench-batch: setup
	$(PY) benchmarks/bench_batch.py

clean:
	rm -rf $(BUILD) dist out
