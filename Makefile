# libtrav - top-level Makefile (GNU make).
#
#   make            build the core build/libtrav.{a,so.*}, the pictures library
#                   build/libtrav-render.{a,so.*}, bin/trav (the core) and bin/trav-render (the pictures: `trav render` runs it)
#   make test       every test: cmocka unit tests, CLI tests, install test, pytest
#   make check      the quick loop: unit tests, the main CLI suites, pytest
#   make asan       unit tests under AddressSanitizer + UBSan (build-asan/)
#   make fuzz       the libFuzzer harnesses, FUZZ_S=60 seconds each (build-fuzz/)
#   make bench      benchmarks (prints one line per benchmark)
#   make demo       the main job on the built-in default terrain -> out/demo/
#   make dataset    simulate the datasets at the paper's scale -> data/ (resumable; DURATION=500)
#   make train      simulate the datasets if missing, train and evaluate the network
#   make results    regenerate the paper's Results that exist so far -> out/results/
#   make report     the paper's Results section -> docs/report.md (QUICK=1: a small one in out/report-quick/)
#   make routes     the route benchmark -> docs/routes.md, docs/routes.json (QUICK=1: out/routes-quick/)
#   make install    PREFIX=/usr/local DESTDIR=
#   make deps       Debian packages (apt) and the Python venv (.venv/)
#
# Toggles: OPENMP=1 WITH_BULLET=1 WITH_OSMESA=1 DEBUG=0 SANITIZER=
# Every goal but clean, uninstall and deps runs scripts/deps.sh first and then
# the real build in a second make (NODEPS=1 skips the first step).

# the version: one place, include/trav/common.h's macros
MAJOR := $(shell sed -n 's/^\#define TRAV_VERSION_MAJOR //p' include/trav/common.h)
MINOR := $(shell sed -n 's/^\#define TRAV_VERSION_MINOR //p' include/trav/common.h)
PATCH := $(shell sed -n 's/^\#define TRAV_VERSION_PATCH //p' include/trav/common.h)
VERSION := $(MAJOR).$(MINOR).$(PATCH)

NODEPS ?= 0
WITH_BULLET ?= 1
WITH_OSMESA ?= 1

# First step.  The build below reads the installed packages when make parses
# this file ($(shell pkg-config ...) for Bullet, OSMesa, GDAL, cmocka), so on a
# machine without them the packages must be installed before that parse: this
# make only runs scripts/deps.sh, with the toggles (it leaves out Bullet and
# Eigen for WITH_BULLET=0, OSMesa for WITH_OSMESA=0), and then runs the goals
# in a second make with NODEPS=1.  Variables given on the command line reach
# it through MAKEFLAGS, and so does -j.
NODEPS_GOALS := clean uninstall deps
DEPS_FIRST :=
ifeq ($(NODEPS),0)
ifneq ($(filter-out $(NODEPS_GOALS),$(or $(MAKECMDGOALS),all)),)
DEPS_FIRST := 1
endif
endif

ifeq ($(DEPS_FIRST),1)

.PHONY: deps-then-make $(or $(MAKECMDGOALS),all)
$(or $(MAKECMDGOALS),all): deps-then-make
	@:
deps-then-make:
	@WITH_BULLET=$(WITH_BULLET) WITH_OSMESA=$(WITH_OSMESA) CC="$(CC)" \
	    FUZZ=$(if $(filter fuzz,$(MAKECMDGOALS)),1,0) ./scripts/deps.sh
	@$(MAKE) --no-print-directory NODEPS=1 $(MAKECMDGOALS)

else

PREFIX ?= /usr/local
DESTDIR ?=
OPENMP ?= 1
DEBUG ?= 0
SANITIZER ?=
BUILD ?= build

CC ?= cc
CXX ?= c++
PKG_CONFIG ?= pkg-config

ifeq ($(DEBUG),1)
OPT ?= -O0 -g3
else
OPT ?= -O2 -g
endif

WARN := -Wall -Wextra
CPPFLAGS_ALL := -Iinclude -Ilib -DTRAV_BUILD $(CPPFLAGS)
# -ffp-contract=off: a * b + c is rounded twice, as written, with every
# compiler (clang fuses it by default, also when it folds constants): the
# bit-identities the tests hold (tiles, threads, code paths) and the physics
# fingerprint rest on it; the kernels fuse where they say so (VFMA).
FPFLAGS := -ffp-contract=off
CFLAGS_ALL := -std=c11 -D_POSIX_C_SOURCE=200809L $(OPT) $(WARN) -Werror=implicit-function-declaration $(FPFLAGS) -fPIC -fvisibility=hidden $(CFLAGS)
CXXFLAGS_ALL := -std=c++17 $(OPT) $(WARN) $(FPFLAGS) -fPIC -fvisibility=hidden $(CXXFLAGS)
LDLIBS_ALL := -lz -lm

ifeq ($(OPENMP),1)
CFLAGS_ALL += -fopenmp
CXXFLAGS_ALL += -fopenmp
LDFLAGS_OMP := -fopenmp
endif

ifneq ($(SANITIZER),)
SANFLAGS := -fsanitize=$(SANITIZER) -fno-omit-frame-pointer -fno-sanitize-recover=undefined
CFLAGS_ALL += $(SANFLAGS)
CXXFLAGS_ALL += $(SANFLAGS)
LDFLAGS_SAN := $(SANFLAGS)
endif

# Two libraries (docs/architecture.md):
#   libtrav         the core, lib/*.c lib/*.cpp: Bullet (optional), zlib, OpenMP, libm
#   libtrav-render  the pictures, lib/render/*.c: PNG, colour maps, layouts and
#                   the OSMesa 3D renders (optional); links libtrav
# Nothing of OSMesa reaches the core: its flags are RENDER_* only.
LIB_C := $(sort $(wildcard lib/*.c))
RENDER_C := $(sort $(wildcard lib/render/*.c))
RENDER_CPPFLAGS :=
RENDER_LIBS :=
LIB_CXX := $(sort $(wildcard lib/*.cpp))
ifeq ($(WITH_BULLET),1)
CPPFLAGS_ALL += -DTRAV_WITH_BULLET $(shell $(PKG_CONFIG) --cflags bullet 2>/dev/null) -I/usr/include/eigen3
LDLIBS_ALL += $(shell $(PKG_CONFIG) --libs bullet 2>/dev/null)
LIB_C := $(filter-out lib/sim_none.c,$(LIB_C))
else
LIB_CXX := $(filter-out lib/sim%.cpp,$(LIB_CXX))
endif
ifeq ($(WITH_OSMESA),1)
RENDER_CPPFLAGS += -DTRAV_WITH_OSMESA
RENDER_LIBS += $(shell $(PKG_CONFIG) --libs osmesa 2>/dev/null || echo -lOSMesa)
RENDER_C := $(filter-out lib/render/render3d_none.c,$(RENDER_C))
else
RENDER_C := $(filter-out lib/render/render3d.c,$(RENDER_C))
endif
LD := $(if $(LIB_CXX),$(CXX),$(CC))

LIB_OBJ := $(LIB_C:%.c=$(BUILD)/obj/%.o) $(LIB_CXX:%.cpp=$(BUILD)/obj/%.o)
RENDER_OBJ := $(RENDER_C:%.c=$(BUILD)/obj/%.o)
TOOL_SRC := $(sort $(wildcard tools/*.c))
TOOL_OBJ := $(TOOL_SRC:%.c=$(BUILD)/obj/%.o)
# two programs (issue 26): trav-render draws (`trav render` runs it), so that
# trav itself links neither the pictures library nor OSMesa and LLVM
RENDER_TOOL_OBJ := $(filter $(BUILD)/obj/tools/render_%.o $(BUILD)/obj/tools/cmd_render.o,$(TOOL_OBJ))
MAIN_OBJ := $(BUILD)/obj/tools/trav.o $(BUILD)/obj/tools/trav_render.o
COMMON_TOOL_OBJ := $(filter-out $(RENDER_TOOL_OBJ) $(MAIN_OBJ),$(TOOL_OBJ))
TEST_SRC := $(sort $(wildcard tests/test_*.c))
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
# the unit tests of the pictures, and test_raster of the tools' GDAL raster I/O
# (tools/raster*.c); every other test links the core alone
TEST_RENDER_BIN := $(addprefix $(BUILD)/tests/,test_image test_render3d test_robustness)
# the raster I/O and the band contract its writer applies (tools/maps.c)
TEST_RASTER_OBJ := $(filter $(BUILD)/obj/tools/raster%.o,$(TOOL_OBJ)) $(BUILD)/obj/tools/maps.o
BENCH_SRC := $(sort $(wildcard bench/bench_*.c))
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(BUILD)/bench/%)

GDAL_CFLAGS := $(shell $(PKG_CONFIG) --cflags gdal 2>/dev/null)
GDAL_LIBS := $(shell $(PKG_CONFIG) --libs gdal 2>/dev/null || echo -lgdal)
CMOCKA_LIBS := $(shell $(PKG_CONFIG) --libs cmocka 2>/dev/null || echo -lcmocka)

STATIC := $(BUILD)/libtrav.a
SHARED := $(BUILD)/libtrav.so.$(VERSION)
# ABI rule (docs/architecture.md): on 0.x every minor version may break the
# ABI, so the soname carries it (libtrav.so.0.4); from 1.0 on, the major only
ABI := $(if $(filter 0,$(MAJOR)),$(MAJOR).$(MINOR),$(MAJOR))
SONAME := libtrav.so.$(ABI)
RSTATIC := $(BUILD)/libtrav-render.a
RSHARED := $(BUILD)/libtrav-render.so.$(VERSION)
RSONAME := libtrav-render.so.$(ABI)
# The default build's program is bin/trav (what the README and scripts run);
# another BUILD directory keeps its own (BUILD/trav: like bin/trav one level
# below the source tree, so it finds ./weights the same way), so a core or sanitizer
# build never replaces it.  tests/run_all.sh runs the one of its BUILD.
TRAV := $(if $(filter build,$(BUILD)),bin/trav,$(BUILD)/trav)
TRAV_RENDER := $(dir $(TRAV))trav-render
PY := .venv/bin/python

.PHONY: all lib tools tests benches test check unit asan bench demo install uninstall deps clean \
        python-lib train results dataset report routes fuzz fuzz-build
all: lib tools

deps:
	@WITH_BULLET=$(WITH_BULLET) WITH_OSMESA=$(WITH_OSMESA) CC="$(CC)" ./scripts/deps.sh

lib: $(STATIC) $(SHARED) $(BUILD)/libtrav.so $(BUILD)/$(SONAME) \
     $(RSTATIC) $(RSHARED) $(BUILD)/libtrav-render.so $(BUILD)/$(RSONAME)
tools: $(TRAV) $(TRAV_RENDER)
tests: $(TEST_BIN)
benches: $(BENCH_BIN)

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_ALL) $(CFLAGS_ALL) -MMD -MP -c $< -o $@

$(BUILD)/obj/lib/render/%.o: lib/render/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_ALL) $(RENDER_CPPFLAGS) $(CFLAGS_ALL) -MMD -MP -c $< -o $@

$(BUILD)/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CPPFLAGS_ALL) $(CXXFLAGS_ALL) -MMD -MP -c $< -o $@

# The installed share directory (weights, vehicles) is compiled into the tools
# (tools/cli.c): a stamp holding PREFIX, rewritten only when PREFIX differs
# from the last build's, makes `make install PREFIX=P` after a plain `make`
# rebuild trav with P/share/libtrav.
PREFIX_STAMP := $(BUILD)/prefix.stamp
.PHONY: FORCE
$(PREFIX_STAMP): FORCE
	@mkdir -p $(dir $@)
	@echo '$(PREFIX)' | cmp -s - $@ || echo '$(PREFIX)' > $@
$(BUILD)/obj/tools/cli.o: $(PREFIX_STAMP)
# trav --version names the features, trav-render's 3-D renders too
$(BUILD)/obj/tools/trav.o: CPPFLAGS_ALL += $(RENDER_CPPFLAGS)
$(BUILD)/obj/tools/%.o: tools/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_ALL) -DTRAV_SHARE_DIR='"$(PREFIX)/share/libtrav"' $(GDAL_CFLAGS) $(CFLAGS_ALL) -MMD -MP -c $< -o $@

$(STATIC): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(SHARED): $(LIB_OBJ)
	$(LD) -shared -Wl,-soname,$(SONAME) $(LDFLAGS_OMP) $(LDFLAGS_SAN) $(LDFLAGS) -o $@ $^ $(LDLIBS_ALL)

$(BUILD)/$(SONAME) $(BUILD)/libtrav.so: $(SHARED)
	ln -sf $(notdir $(SHARED)) $@

$(RSTATIC): $(RENDER_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

# links the core's shared library; $ORIGIN finds it next to this one (build/
# and PREFIX/lib alike)
$(RSHARED): $(RENDER_OBJ) $(BUILD)/libtrav.so $(BUILD)/$(SONAME)
	$(CC) -shared -Wl,-soname,$(RSONAME) -Wl,-rpath,'$$ORIGIN' $(LDFLAGS_OMP) $(LDFLAGS_SAN) $(LDFLAGS) \
	    -o $@ $(RENDER_OBJ) -L$(BUILD) -ltrav $(RENDER_LIBS) -lz -lm

$(BUILD)/$(RSONAME) $(BUILD)/libtrav-render.so: $(RSHARED)
	ln -sf $(notdir $(RSHARED)) $@

$(TRAV): $(COMMON_TOOL_OBJ) $(BUILD)/obj/tools/trav.o $(STATIC) | $(TRAV_RENDER)
	@mkdir -p $(dir $@)
	$(LD) $(LDFLAGS_OMP) $(LDFLAGS_SAN) $(LDFLAGS) -o $@ $(COMMON_TOOL_OBJ) $(BUILD)/obj/tools/trav.o \
	    $(STATIC) $(GDAL_LIBS) $(LDLIBS_ALL)
$(TRAV_RENDER): $(COMMON_TOOL_OBJ) $(RENDER_TOOL_OBJ) $(BUILD)/obj/tools/trav_render.o $(RSTATIC) $(STATIC)
	@mkdir -p $(dir $@)
	$(LD) $(LDFLAGS_OMP) $(LDFLAGS_SAN) $(LDFLAGS) -o $@ $(COMMON_TOOL_OBJ) $(RENDER_TOOL_OBJ) \
	    $(BUILD)/obj/tools/trav_render.o $(RSTATIC) $(STATIC) $(GDAL_LIBS) $(RENDER_LIBS) $(LDLIBS_ALL)

$(TEST_RENDER_BIN): TEST_LINK = $(RSTATIC)
$(TEST_RENDER_BIN): TEST_LIBS = $(RENDER_LIBS)
$(TEST_RENDER_BIN): $(RSTATIC)
$(BUILD)/tests/test_raster: TEST_LINK = $(TEST_RASTER_OBJ)
$(BUILD)/tests/test_raster: TEST_LIBS = $(GDAL_LIBS)
$(BUILD)/tests/test_raster: $(TEST_RASTER_OBJ)

# test_alloc_fail with the simulator: the global operator new over lib/alloc.c
# (tests/alloc_fail_new.cpp), so that the simulation's C++ allocations are
# failed in turn too
ifneq ($(LIB_CXX),)
$(BUILD)/tests/test_alloc_fail: TEST_LINK = $(BUILD)/obj/tests/alloc_fail_new.o
$(BUILD)/tests/test_alloc_fail: $(BUILD)/obj/tests/alloc_fail_new.o
endif

$(BUILD)/tests/%: tests/%.c $(STATIC)
	@mkdir -p $(dir $@)
	$(LD) $(CPPFLAGS_ALL) $(if $(filter $(LD),$(CXX)),-x c -std=c11 $(OPT) $(WARN) $(FPFLAGS),$(CFLAGS_ALL)) \
	    $(LDFLAGS_OMP) $(LDFLAGS_SAN) -MMD -MP -o $@ $< -x none $(TEST_LINK) $(STATIC) \
	    $(CMOCKA_LIBS) $(TEST_LIBS) $(LDLIBS_ALL)

$(BUILD)/bench/%: bench/%.c $(STATIC)
	@mkdir -p $(dir $@)
	$(LD) $(CPPFLAGS_ALL) $(if $(filter $(LD),$(CXX)),-x c -std=c11 $(OPT) $(WARN) $(FPFLAGS) -fopenmp,$(CFLAGS_ALL)) \
	    $(LDFLAGS_OMP) -o $@ $< -x none $(STATIC) $(LDLIBS_ALL)

# The Python package finds build/libtrav.so (and, only when it draws,
# build/libtrav-render.so) by itself; `make python-lib` also copies both into
# python/libtrav/ for a pip install.
python-lib: lib
	cp -L $(BUILD)/libtrav.so python/libtrav/libtrav.so
	cp -L $(BUILD)/libtrav-render.so python/libtrav/libtrav-render.so

# Every test; the summary line at the end counts suites.
test: lib tools tests
	@BUILD=$(BUILD) TRAV=$(CURDIR)/$(TRAV) ./tests/run_all.sh

# The edit-compile-test loop (a few minutes): unit tests, the main CLI suites, pytest.
check: lib tools tests
	@BUILD=$(BUILD) TRAV=$(CURDIR)/$(TRAV) ./tests/run_all.sh --check

# Unit tests only (no CLI, install or Python tests).
unit: lib tests
	@./tests/run_all.sh --unit-only

# -O2: the sweep kernels' loops are vectorised as in the default build, which
# halves the suites' time under the sanitizers against -O1 (test_sweep 143 s
# against 307 s on 2 cores); ASan and UBSan check the same accesses.
asan:
	$(MAKE) NODEPS=1 BUILD=build-asan SANITIZER=address,undefined OPT="-O2 -g" lib tests
	@ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 BUILD=build-asan ./tests/run_all.sh --unit-only

# Fuzzing (tests/fuzz/, docs/fuzzing.md): the harnesses built with clang's
# libFuzzer under ASan + UBSan in build-fuzz/ (the core build: no simulator,
# no OSMesa, no OpenMP), then each run FUZZ_S seconds on its seed corpus by
# tests/fuzz/run.sh, which fails on any crash, leak, UB or timeout and keeps
# the input in build-fuzz/crashes/NAME/.  The library and tools objects are
# instrumented (-fsanitize=fuzzer-no-link), the harnesses link libFuzzer.
FUZZ_S ?= 60
FUZZ_BUILD := build-fuzz
FUZZ_NAMES := $(patsubst tests/fuzz/fuzz_%.c,%,$(sort $(wildcard tests/fuzz/fuzz_*.c)))
FUZZ_BIN := $(FUZZ_NAMES:%=$(BUILD)/fuzz/fuzz_%)
# the tools' objects but the mains (tools/trav.c, trav_render.c), as an archive: a harness pulls
# in only what it calls
FUZZ_TOOLS := $(BUILD)/fuzz/libtools.a
fuzz:
	$(MAKE) --no-print-directory NODEPS=1 BUILD=$(FUZZ_BUILD) CC=clang CXX=clang++ OPENMP=0 \
	    WITH_BULLET=0 WITH_OSMESA=0 SANITIZER=address,undefined OPT="-O1 -g" \
	    CFLAGS=-fsanitize=fuzzer-no-link fuzz-build
	@BUILD=$(FUZZ_BUILD) FUZZ_S=$(FUZZ_S) ./tests/fuzz/run.sh $(FUZZ_NAMES)
fuzz-build: $(FUZZ_BIN)
$(FUZZ_TOOLS): $(filter-out $(MAIN_OBJ),$(TOOL_OBJ))
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FUZZ_TOOLS) $(RSTATIC) $(STATIC)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_ALL) -Itools $(GDAL_CFLAGS) $(CFLAGS_ALL) -fsanitize=fuzzer $(LDFLAGS) -MMD -MP \
	    -o $@ $< $(FUZZ_TOOLS) $(RSTATIC) $(STATIC) $(GDAL_LIBS) $(LDLIBS_ALL)

bench: lib tools benches
	@./bench/run_all.sh

demo: all
	@./scripts/demo.sh

# 40 procedural terrains x 20 vehicles x DURATION s and the real patches of
# ../shared/terrains/real x 10 vehicles (scripts/gen_data.sh, docs/dataset.md).
DURATION ?= 500
dataset: all
	@DURATION=$(DURATION) ./scripts/gen_data.sh data

train: all
	@./scripts/train.sh

# Regenerate what exists of the paper's Results (docs/results.md).
results: all
	@./scripts/results.sh

# The paper's Results section regenerated on our simulator, data and model
# (scripts/report/report.py): docs/report.md, docs/img/report/, docs/report.json.
# QUICK=1: tiny data made on the spot, out/report-quick/ (tests/cli/test_report_quick.sh).
QUICK ?= 0
report: all
	@QUICK=$(QUICK) PYTHONPATH=python $(PY) scripts/report/report.py

# The route benchmark (scripts/routes/routes.py, docs/routes.md): plan seeded
# start/goal pairs on several terrains with every planner, drive every route,
# diagnose every stop.  About 15 minutes on one core; cached in out/routes-cache/.
# QUICK=1: two small terrains, 4 pairs (tests/cli/test_routes_quick.sh).
routes: all
	@QUICK=$(QUICK) PYTHONPATH=python $(PY) scripts/routes/routes.py

install: lib tools
	install -d $(DESTDIR)$(PREFIX)/include/trav $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 include/trav.h include/trav_render.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 include/trav/*.h $(DESTDIR)$(PREFIX)/include/trav/
	install -m 644 $(STATIC) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(SHARED) $(DESTDIR)$(PREFIX)/lib/
	ln -sf $(notdir $(SHARED)) $(DESTDIR)$(PREFIX)/lib/$(SONAME)
	ln -sf $(notdir $(SHARED)) $(DESTDIR)$(PREFIX)/lib/libtrav.so
	install -m 644 $(RSTATIC) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(RSHARED) $(DESTDIR)$(PREFIX)/lib/
	ln -sf $(notdir $(RSHARED)) $(DESTDIR)$(PREFIX)/lib/$(RSONAME)
	ln -sf $(notdir $(RSHARED)) $(DESTDIR)$(PREFIX)/lib/libtrav-render.so
	install -m 755 $(TRAV) $(TRAV_RENDER) $(DESTDIR)$(PREFIX)/bin/
	install -d $(DESTDIR)$(PREFIX)/share/libtrav/weights $(DESTDIR)$(PREFIX)/share/libtrav/vehicles
	install -m 644 weights/*.trvw $(DESTDIR)$(PREFIX)/share/libtrav/weights/
	install -m 644 vehicles/*.ini $(DESTDIR)$(PREFIX)/share/libtrav/vehicles/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' \
	    -e 's|@PRIVATE_LIBS@|$(strip $(if $(filter 1,$(OPENMP)),-lgomp) $(if $(LIB_CXX),-lstdc++) -lm)|g' \
	    -e 's|@REQUIRES_PRIVATE@|zlib$(if $(filter 1,$(WITH_BULLET)), bullet)|g' \
	    libtrav.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/libtrav.pc
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' \
	    -e 's|@PRIVATE_LIBS@|$(strip $(if $(filter 1,$(OPENMP)),-lgomp) -lm)|g' \
	    -e 's|@REQUIRES_PRIVATE@|zlib$(if $(filter 1,$(WITH_OSMESA)), osmesa)|g' \
	    libtrav-render.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/libtrav-render.pc

uninstall:
	rm -rf $(DESTDIR)$(PREFIX)/include/trav $(DESTDIR)$(PREFIX)/include/trav.h
	rm -rf $(DESTDIR)$(PREFIX)/include/trav_render.h
	rm -f $(DESTDIR)$(PREFIX)/lib/libtrav.* $(DESTDIR)$(PREFIX)/lib/libtrav-render.* $(DESTDIR)$(PREFIX)/bin/trav $(DESTDIR)$(PREFIX)/bin/trav-render
	rm -f $(DESTDIR)$(PREFIX)/lib/pkgconfig/libtrav.pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/libtrav-render.pc
	rm -rf $(DESTDIR)$(PREFIX)/share/libtrav

clean:
	rm -rf build build-asan build-fuzz bin python/libtrav/libtrav.so python/libtrav/libtrav-render.so

-include $(shell find $(BUILD) build-asan -name '*.d' 2>/dev/null)

endif

# The QGIS Processing provider (qgis/libtrav_processing, docs/qgis.md):
#   make qgis-plugin   build/libtrav_processing.zip (Plugin Manager > Install from ZIP)
#   make test-qgis     its headless test against Debian's PyQGIS; QGIS=1 has
#                      scripts/deps.sh install python3-qgis (for this goal only)
ifneq ($(filter test-qgis,$(MAKECMDGOALS)),)
export QGIS := 1
endif
ifneq ($(DEPS_FIRST),1)
.PHONY: qgis-plugin test-qgis
qgis-plugin:
	@mkdir -p $(BUILD)
	@python3 scripts/qgis_plugin_zip.py qgis/libtrav_processing $(BUILD)/libtrav_processing.zip
# the system Python: PyQGIS is built for it, not for .venv's; the provider runs bin/trav
test-qgis: all
	QT_QPA_PLATFORM=offscreen TRAV_UNDER_TEST=$(CURDIR)/$(TRAV) /usr/bin/python3 tests/qgis/test_provider.py
endif
