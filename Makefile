# Two commands set everything up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# DDS discovery stays on this machine; each run picks its own domain unless told one.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= $(shell echo $$(( $$$$ % 90 + 5 )))

.PHONY: demo test bench soak clean

$(STAMP): requirements.txt requirements-test.txt requirements-ray.txt setup.py $(wildcard wbk_ros/*/*.c wbk_ros/core/*.h)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements-test.txt
	$(PY) -m pip install --quiet --no-deps --editable .
	touch $@

demo: $(STAMP)
	$(VENV)/bin/wbk_demo --with-node $(DEMO_ARGS)

test: $(STAMP)
	$(PY) -m pytest -q -n 2 test

bench: $(STAMP)
	$(PY) bench/run_bench.py

soak: $(STAMP)
	cd bench && ../$(PY) soak.py

clean:
	rm -rf $(VENV) build install log .pytest_cache
