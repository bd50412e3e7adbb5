# Two commands on a fresh machine: `make run` (the study) and `make test` (every test).
# All Python runs on the interpreter YADE embeds (Debian's), never a pyenv/venv one.
PYTHON ?= /usr/bin/python3
BUILD  ?= reference_solver/build
DEM2D  := $(BUILD)/dem2d
SCENE  ?= scenes/oedometer80.toml
MODE   ?=
BENCH  ?= full
JOBS   ?= 2

# python3-siconos: the peer solver; a test checks that Siconos reads dem2d's problem dumps.
DEBS       := yade python3-numpy python3-scipy python3-pandas python3-matplotlib \
              python3-pytest python3-pytest-xdist python3-tqdm python3-siconos python3-dask python3-distributed \
              python3-vtk9 python3-hypothesis python3-jinja2 chromium cmake g++ make \
              libtomlplusplus-dev libgtest-dev libeigen3-dev libsuitesparse-dev libglpk-dev nlohmann-json3-dev libssl-dev

export PYTHON

.PHONY: all deps build run test ctest pytest report verify bench regold docs packing clean fuzz \
        convergence sensitivity granulometry granulometry-packings

all: build

# Installs only what `dpkg -s` says is missing (apt lists refreshed once, when needed).
define install_missing
	@missing=$$(for p in $(1); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing" $$missing; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi
endef

deps:
	$(call install_missing,$(DEBS))

build: deps
	@cmake -S reference_solver -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	$(PYTHON) -m comparison study $(SCENE)

report:
	$(PYTHON) -m comparison report $(SCENE)

verify: build
	$(PYTHON) -m comparison verify

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	$(PYTHON) -m pytest tests -q -n $(JOBS) --dist loadfile

# libFuzzer + AddressSanitizer on the scene and grains loaders (FUZZ_SECONDS, default 10
# minutes); new inputs go to $(BUILD)-fuzz/corpus, the seeds are reference_solver/fuzz/corpus.
FUZZ_DEBS    := clang libclang-rt-14-dev
FUZZ_SECONDS ?= 600
fuzz: deps
	$(call install_missing,$(FUZZ_DEBS))
	@cmake -S reference_solver -B $(BUILD)-fuzz -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_CXX_COMPILER=clang++ -DDEM2D_FUZZ=ON >/dev/null
	@cmake --build $(BUILD)-fuzz --target fuzz_loaders -j $(JOBS)
	@mkdir -p $(BUILD)-fuzz/corpus
	$(BUILD)-fuzz/fuzz_loaders -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	  -print_final_stats=1 $(BUILD)-fuzz/corpus reference_solver/fuzz/corpus

bench: build
	$(PYTHON) -m comparison bench --mode $(BENCH)

# The study's convergence in dt (reference) and in stiffness (YADE against the reference):
# results/convergence/ and README's tables. MODE=quick: the first packing, 10 ms.
convergence: build
	$(PYTHON) -m comparison convergence --mode $(or $(MODE),full) --jobs $(JOBS)

# The assumptions one at a time: results/sensitivity/ and README's table. MODE=quick
# (under 10 minutes) or full.
sensitivity: build
	$(PYTHON) -m comparison sensitivity --mode $(or $(MODE),quick) --jobs $(JOBS)

regold: build
	$(PYTHON) -m comparison regold

docs:
	$(PYTHON) -m comparison docs

# Re-creates the packings: seeded random loose packings settled under gravity by dem2d.
# oedometer32: the paper's 32 discs of 10 mm; seed 4 is the first of seeds 1-12 whose
# settled packing has no column of vertically stacked grains from the floor and no stack
# of more than 3 (comparison/packing.py; seed 1, the earlier packing, had columns of 6).
# oedometer80: the study scene's five packings, diameters 10 mm +- 20 %, seated under
# 50 kPa after settling (as a rig seats a sample before loading: unseated, the loose top
# collapsed under the first load and the pre-break curves changed by 4 % between dt levels).
PACK := $(DEM2D) pack --friction 0.2 --dt 1e-5 --tolerance 1e-5 --max-iterations 2000 \
        --rest-speed 1e-5 --rest-steps 1000 --quiet
packing: build
	$(PACK) --n 32 --radius 0.005 --width 0.045 --seed 4 --out scenes/oedometer32.grains.csv
	mkdir -p scenes/packings/oedometer80
	for s in 1 2 3 4 5; do $(PACK) --n 80 --radius 0.004 --radius-max 0.006 --width 0.09 --seat-pressure 5e4 \
	  --seed $$s --out scenes/packings/oedometer80/seed$$s.grains.csv || exit 1; done

# The granulometry families' packings (comparison/granulometry/families.py: mono, bi,
# uniform, powerlaw; 80 grains, seeds 1-5, settled by `dem2d pack --radii`) and their
# scenes scenes/granulometry/<family>.toml. Existing packings are kept (FORCE=1 redoes them).
granulometry-packings: build
	$(PYTHON) -m comparison granulometry pack --jobs $(JOBS) $(if $(FORCE),--force)

# The granulometry study (issue 12): family x seed x engine on Dask, statistics and
# reports/granulometry/index.html. STUDY=quick (2 seeds, 12 ms) or full (5 seeds, 20 ms);
# DASK_SCHEDULER=tcp://host:8786 sends the runs to an existing cluster.
STUDY ?= full
granulometry: build
	$(PYTHON) -m comparison granulometry run --mode $(STUDY) --jobs $(JOBS)

clean:
	rm -rf results reports bench $(BUILD) $(BUILD)-fuzz
