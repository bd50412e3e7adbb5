# Two commands on a fresh machine: `make run` (the study) and `make test` (every test).
# All Python runs on the interpreter YADE embeds (Debian's), never a pyenv/venv one.
PYTHON ?= /usr/bin/python3
BUILD  ?= reference_solver/build
DEM2D  := $(BUILD)/dem2d
SCENE  ?= scenes/oedometer32.toml
BENCH  ?= full
JOBS   ?= 2

# python3-siconos: the peer solver; a test checks that Siconos reads dem2d's problem dumps.
DEBS       := yade python3-numpy python3-scipy python3-pandas python3-matplotlib \
              python3-pytest python3-tqdm python3-siconos cmake g++ make \
              libtomlplusplus-dev libgtest-dev libeigen3-dev libglpk-dev

export PYTHON

.PHONY: all deps build run test ctest pytest report verify bench regold docs packing clean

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
	$(PYTHON) -m pytest tests -q

bench: build
	$(PYTHON) -m comparison bench --mode $(BENCH)

regold: build
	$(PYTHON) -m comparison regold

docs:
	$(PYTHON) -m comparison docs

# Re-creates the study packing: seeded random loose packing settled under gravity by dem2d.
packing: build
	$(DEM2D) pack --n 32 --radius 0.005 --width 0.045 --seed 1 --dt 1e-5 --tolerance 1e-5 \
	  --max-iterations 2000 --rest-speed 1e-5 --rest-steps 1000 --out scenes/oedometer32.grains.csv --quiet

clean:
	rm -rf results reports bench $(BUILD)
