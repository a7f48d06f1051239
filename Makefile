# Two commands on a fresh Debian 12 machine with Python 3.11: `make demo` and `make test`.
# Both install what is missing (Debian packages, .venv, the CPU build of torch) and are idempotent.
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
# dict-freedict-*: the FreeDict X->English dictionaries the query matcher translates foreign words with (GPL data,
# read at run time, never shipped; mapper/vocab/_bilingual.py), with jpn-eng (romaji, through its kana headwords)
# and eng-hin (Latin-script Hindi, read backwards), and the X->German ones read through deu-eng (the X->English ones
# are small). The matcher works without them, so a machine that cannot install them (no apt, no sudo) still installs
# and tests.
FREEDICT := dict-freedict-spa-eng dict-freedict-fra-eng dict-freedict-deu-eng dict-freedict-ita-eng \
	dict-freedict-por-eng dict-freedict-nld-eng dict-freedict-jpn-eng dict-freedict-eng-hin \
	dict-freedict-spa-deu dict-freedict-fra-deu dict-freedict-ita-deu dict-freedict-por-deu dict-freedict-nld-deu
DEB_PACKAGES := libusb-1.0-0 libgomp1
DEMO_DIR ?= demo_out

.PHONY: install demo test bench clean

install: .stamp-install

.stamp-deb:
	@missing=""; for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi
	@missing=""; for p in $(FREEDICT); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing the optional FreeDict dictionaries:$$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  ( $$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing ) \
	    || echo "FreeDict dictionaries not installed: queries in other languages will not be translated"; \
	fi
	@touch $@

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip setuptools wheel

# torch first and pinned, so no dependency can pull a CUDA build.
.stamp-install: .stamp-deb $(PY) pyproject.toml setup.py native/raster.cpp native/raster_tiles.inc native/align.cpp \
  native/ssim.cpp native/ssim_kernels.inc
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q pybind11 setuptools wheel
	$(PY) -m pip install -q --no-build-isolation -e '.[dev]'
	@# Read the dictionaries into the vocabulary cache now (~30 s once), not at a daemon's first foreign word.
	$(PY) -c "from mapper.vocab._bilingual import installed_bilingual as b; print('FreeDict translations:', len(b().table))" \
	  || echo "FreeDict cache not built: the first foreign query word will build it"
	@touch $@

demo: install
	DEMO_DIR=$(DEMO_DIR) bash scripts/demo.sh

test: install
	$(PY) -m pytest

bench: install
	$(PY) -m bench.run_all

clean:
	rm -rf $(VENV) .stamp-* build *.egg-info $(DEMO_DIR)
