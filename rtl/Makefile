# rtl/Makefile: lint, test, synth and the simulation harness of the raybeat GPU.
#   make lint                    verilator --lint-only -Wall over every top (all scenes)
#   make test                    float vectors (4 widths) + many-pixel frames vs the Rust model
#   make check-scenes            scenes/scene_defs.vh is what scenes/scenes.json generates (lint and test run it)
#   make scene-defs              regenerate scenes/scene_defs.vh from scenes/scenes.json
#   make synth SCENE=box [CORES=4] [FRAC=18]   yosys statistics of one scene's GPU
#   make sim SCENE=box [CORES=4] [FRAC=18] [OBJ=dir] [COPT=-O0] [SIM_CXX=g++] [SIM_CFLAGS=..] [SPLIT=2000] [PGO=1]   build the harness, print its path
# Builds go to ../target/fpga-sim, shared with the server's model cache (server/fpga/src/model.rs);
# every target that writes there creates it first (BUILD=dir moves it).
SHELL := /bin/bash
VERILATOR ?= verilator
YOSYS ?= yosys
PYTHON ?= python3
# The scene table is scenes/scenes.json: "name:id" pairs read from it, never typed here.
SCENE_GEN := $(PYTHON) scenes/gen_scene_defs.py
SCENE_IDS := $(shell $(SCENE_GEN) --make)
$(if $(SCENE_IDS),,$(error cannot read the scene table: '$(SCENE_GEN) --make' failed))
SCENES := $(foreach p,$(SCENE_IDS),$(firstword $(subst :, ,$(p))))
SCENE ?= box
CORES ?= 4
FRAC ?= 18
OPT ?= -O3
# The harness's C++ compiler, its optimisation and extra flags for every one of its
# compiles. Debian's clang++ -O3 -march=native simulates 1.13-1.55x faster (CPU time, median
# 1.33x; it varies with the machine's load) than g++ -O2, clang++ -O2 1.26x (docs/fpga.md,
# "Build flags", side by side with sim/cpu_frames.py; bit-exact: test-gpu-all passes with
# TEST_COPT=-O3 SIM_CXX=clang++ SIM_CFLAGS=-march=native). g++ -O2 is the fallback without
# clang. With the model split into functions of at most SPLIT statements
# (--output-split-cfuncs) a build takes ~30 s instead of ~9 min for the unsplit -O3 model.
SIM_CXX ?= $(if $(shell command -v clang++ 2>/dev/null),clang++,g++)
COPT ?= $(if $(filter clang++,$(SIM_CXX)),-O3,-O2)
SIM_CFLAGS ?= $(if $(filter clang++,$(SIM_CXX)),-march=native,)
SPLIT ?= 2000
# Verilator's own speed flags, as its manual recommends for a fast model (docs/fpga.md,
# "Build flags", has each measured): X values given one fixed value, assertions left out.
VFLAGS ?= --x-assign fast --x-initial fast --noassert
# PGO=1: also profile-guided C++ (gcc): build instrumented, render a 160x120 frame of the
# source camera, rebuild with the profile (three compiles; about 6% fewer CPU seconds).
PGO ?= 0
# $(call scene_id,NAME): the id scenes.json gives NAME, "bad" for a name it does not list
scene_id = $(or $(patsubst $(strip $(1)):%,%,$(filter $(strip $(1)):%,$(SCENE_IDS))),bad)
INC := -Ifloat -Icommon -Ivector -Isdf -Iscenes -Imarch -Itop
SRC := $(wildcard float/*.v common/*.v vector/*.v sdf/*.v scenes/*.v march/*.v top/*.v)
BUILD ?= ../target/fpga-sim
VEC := ../tests/vectors

.PHONY: lint test test-float test-gpu test-gpu-all synth sim check-scenes scene-defs
check-scenes:
	@$(SCENE_GEN) --check

scene-defs:
	@$(SCENE_GEN)

lint: check-scenes
	@for p in $(SCENE_IDS); do \
	  $(VERILATOR) --lint-only -Wall lint.vlt $(INC) $(SRC) --top-module raybeat_top -GSCENE=$${p#*:} || { echo "lint: scene $${p%%:*} failed"; exit 1; }; \
	done
	@for f in 10 14 23; do $(VERILATOR) --lint-only -Wall lint.vlt +define+FP_FRAC=$$f $(INC) $(SRC) --top-module raybeat_top -GSCENE=$(call scene_id,menger) || exit 1; done
	@$(VERILATOR) --lint-only --timing -Wall -Wno-DECLFILENAME -Wno-UNUSEDSIGNAL -Wno-BLKSEQ lint.vlt +define+TB_N=1 +define+TB_DIR=\"x\" $(INC) tb/tb_float.sv $(SRC) --top-module tb_float
	@echo "lint: clean ($(words $(SCENES)) scenes of scenes/scenes.json, 4 fraction widths; testbench with its unused-field and blocking-counter warnings waived)"

# ---- float blocks against the Rust model's vectors, bit for bit
FLOAT_WIDTHS := 18 10 14 23
test-float:
	@mkdir -p $(BUILD)
	@for f in $(FLOAT_WIDTHS); do \
	  n=$$(wc -l < $(VEC)/float_f$$f/add.hex); \
	  $(VERILATOR) --binary -O1 --x-assign fast -Wno-fatal lint.vlt +define+FP_FRAC=$$f +define+TB_N=$$n +define+TB_DIR=\"$(abspath $(VEC))/float_f$$f\" \
	    $(INC) tb/tb_float.sv $(SRC) --top-module tb_float -Mdir $(BUILD)/tb_float_f$$f -o tb_float >/dev/null || exit 1; \
	  $(BUILD)/tb_float_f$$f/tb_float || exit 1; \
	done

# ---- many different pixels through the whole pipeline, every one against the model
# the default set covers every block (menger: box, wrap, cross, levels; box_c2: another core
# count, the iteration cap, fog, shading) in 3 builds; test-gpu-all runs every scene (7 builds)
# The pipeline frames are built unoptimised (quick to build); TEST_COPT=-O3 TEST_TAG=_O3 (with
# SIM_CXX/SIM_CFLAGS) checks that an optimised build is bit-exact too.
TEST_COPT ?= -O0
TEST_TAG ?= _O0
GPU_CASES ?= $(VEC)/gpu/box_c4.regs $(VEC)/gpu/box_c2_cap_shade.regs $(VEC)/gpu/menger_c4.regs
test-gpu:
	@test -n "$(GPU_CASES)" || { echo "no GPU vectors in $(VEC)/gpu"; exit 1; }
	@mkdir -p $(BUILD)
	@for r in $(GPU_CASES); do \
	  base=$${r%.regs}; name=$$(basename $$base); scene=$$(head -1 $$r | sed 's/^# scene //;s/ .*//'); cores=$$(head -1 $$r | sed 's/.*cores //'); \
	  $(MAKE) -s sim SCENE=$$scene CORES=$$cores COPT=$(TEST_COPT) OBJ=$(BUILD)/sim_$${scene}_c$${cores}_f18$(TEST_TAG) >/dev/null || exit 1; \
	  out=$(BUILD)/gpu-$$name.px; \
	  ( grep -v '^#' $$r; echo "go $$(realpath -m $$out)"; echo quit ) | $(BUILD)/sim_$${scene}_c$${cores}_f18$(TEST_TAG)/harness > $(BUILD)/gpu-$$name.out || exit 1; \
	  if ! head -c 200 $(BUILD)/gpu-$$name.out | head -1 | grep -q '^frame'; then echo "FAIL $$name: $$(head -1 $(BUILD)/gpu-$$name.out)"; exit 1; fi; \
	  if ! cmp -s $$out $$base.px; then echo "FAIL $$name: pixels differ from the software model:"; diff $$base.px $$out | head -5; exit 1; fi; \
	  stats=$$(head -1 $(BUILD)/gpu-$$name.out | cut -d' ' -f2-8); want=$$(cat $$base.stats); \
	  if [ "$$stats" != "$$want" ]; then echo "FAIL $$name: stats '$$stats' != model '$$want'"; exit 1; fi; \
	  echo "PASS gpu $$name: $$(wc -l < $$out) pixels and stats ($$stats) bit-exact with the software model"; \
	done

test: check-scenes test-float test-gpu

test-gpu-all:
	@$(MAKE) -s test-gpu GPU_CASES="$(wildcard $(VEC)/gpu/*.regs)"

# ---- simulation harness (one per scene, cores and width)
SIM_DIR = $(if $(OBJ),$(OBJ),$(BUILD)/sim_$(SCENE)_c$(CORES)_f$(FRAC))
sim:
	@test "$(call scene_id,$(SCENE))" != bad || { echo "unknown SCENE=$(SCENE) (one of: $(SCENES))"; exit 2; }
	@mkdir -p $(SIM_DIR)
	@$(VERILATOR) --cc --exe --build $(OPT) --output-split-cfuncs $(SPLIT) $(VFLAGS) -Wno-fatal -j 2 \
	  -CFLAGS "-DFP_FRAC_INFO=$(FRAC) $(SIM_CFLAGS)" -MAKEFLAGS "OPT_FAST=$(COPT) OPT_SLOW=-O1 OPT_GLOBAL=-O2 CXX=$(SIM_CXX) LINK=$(SIM_CXX)" lint.vlt +define+FP_FRAC=$(FRAC) $(INC) $(SRC) $(abspath sim/harness.cpp) \
	  --top-module raybeat_top -GSCENE=$(call scene_id,$(SCENE)) -GCORES=$(CORES) -Mdir $(SIM_DIR) -o harness >$(SIM_DIR)/build.log 2>&1 \
	  || { tail -20 $(SIM_DIR)/build.log; exit 1; }
	@if [ "$(PGO)" = 1 ] && [ "$(SIM_CXX)" != g++ ]; then echo "PGO=1 is gcc's profile format: add SIM_CXX=g++"; exit 2; fi
	@if [ "$(PGO)" = 1 ]; then \
	  pgo() { rm -f $(SIM_DIR)/*.o $(SIM_DIR)/*.a $(SIM_DIR)/harness; \
	    $(MAKE) -s -C $(SIM_DIR) -f Vraybeat_top.mk OPT_FAST="$(COPT) $$1" OPT_SLOW=-O1 OPT_GLOBAL=-O2 LDFLAGS="$$2" harness >>$(SIM_DIR)/build.log 2>&1 \
	      || { tail -20 $(SIM_DIR)/build.log; exit 1; }; }; \
	  rm -f $(SIM_DIR)/*.gcda; \
	  pgo -fprofile-generate -fprofile-generate; \
	  ( grep -v '^#' $(VEC)/speed/box.regs; echo "w 1 a0"; echo "w 2 78"; echo go; echo quit ) | $(SIM_DIR)/harness >/dev/null || exit 1; \
	  pgo "-fprofile-use -fprofile-correction -Wno-missing-profile" ""; \
	fi
	@echo $(abspath $(SIM_DIR))/harness

# ---- yosys: coarse-grained cells (adders, multipliers, muxes), flip-flop and memory bits
synth:
	@test "$(call scene_id,$(SCENE))" != bad || { echo "unknown SCENE=$(SCENE)"; exit 2; }
	@mkdir -p $(BUILD)
	@$(YOSYS) -q -l $(BUILD)/synth_$(SCENE)_c$(CORES)_f$(FRAC).log -p "\
	  read_verilog -sv -DFP_FRAC=$(FRAC) $(INC) $(SRC); \
	  chparam -set SCENE $(call scene_id,$(SCENE)) -set CORES $(CORES) gpu_core; \
	  hierarchy -top gpu_core; proc; flatten; opt -full; wreduce; memory; opt -full; \
	  tee -o $(BUILD)/synth_$(SCENE)_c$(CORES)_f$(FRAC).stat stat -width" >/dev/null
	@python3 sim/synth_summary.py $(BUILD)/synth_$(SCENE)_c$(CORES)_f$(FRAC).stat $(SCENE) $(CORES) $(FRAC)
