# GINO - the two commands of the README's Quick start:
#   make run    set up .venv if needed, open the GUI on the bundled sample run
#   make test   set up .venv if needed, run the whole test suite

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.gino-installed
# Qt's runtime libraries (offscreen and X11); Debian/Ubuntu package names
QT_LIBS := libglib2.0-0 libgl1 libegl1 libxkbcommon0 libfontconfig1 libdbus-1-3
QT_X11_LIBS := libxkbcommon-x11-0 libxcb-cursor0 libxcb-icccm4 libxcb-keysyms1 \
               libxcb-image0 libxcb-render-util0 libxcb-shape0

.PHONY: run test wheel sysdeps sysdeps-x11 sample-data bench clean

run: sysdeps-x11 $(STAMP)
	$(VENV)/bin/gino-gui sample_data/sample_run.toml

test: sysdeps $(STAMP)
	QT_QPA_PLATFORM=offscreen $(PY) -m pytest -q -ra

# dist/: the sdist, the pure wheel (any platform: kernels compile on the first run) and the
# platform wheel with the compiled kernels of this Python and platform (tools/build_wheel.py)
wheel: $(STAMP)
	nice $(PY) tools/build_wheel.py --out dist

sample-data: $(STAMP)
	$(PY) sample_data/make_sample_data.py

bench: $(STAMP)
	for f in bench/bench_*.py; do $(PY) $$f || exit 1; done

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "GINO needs Python >= 3.11, found " + sys.version.split()[0])'
	@test -x $(PY) || $(PYTHON) -m venv $(VENV) || { echo "Could not create $(VENV): install the venv module (sudo apt-get install python3-venv) and run make again."; exit 1; }
	$(PY) -m pip install --upgrade pip
	@# the distribution was called gino before it became gino-ins: drop that editable install
	@$(PY) -m pip uninstall -y -q gino 2>/dev/null || true
	$(PY) -m pip install -e '.[test]'
	@touch $(STAMP)

sysdeps:
	@LIBS="$(QT_LIBS)" sh .ci/sysdeps.sh

sysdeps-x11:
	@LIBS="$(QT_LIBS) $(if $(DISPLAY),$(QT_X11_LIBS))" sh .ci/sysdeps.sh

clean:
	rm -rf $(VENV) build dist *.egg-info
