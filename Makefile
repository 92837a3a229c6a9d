# Thin aliases for the exact commands CI and users run.
CARGO ?= cargo
TBI    = target/release/tbi


.PHONY: all build install run paper bless test slurm-test python python-test en1991-example en1991-examples screen-example uncertainty-example bench bench-sweep lint fmt fmt-check clippy doc validate

all: build

build:
	$(CARGO) build --release --workspace --bins

## Put `tbi` on PATH (~/.cargo/bin), built with the `dist` profile (thin LTO, one codegen unit).
install:
	$(CARGO) install --locked --profile dist --path crates/tbi-study --bin tbi

## The main job: the paper's reference study (Figs. 6, 9, 10, 12) into results/paper/ with its report.
run: build
	$(TBI) paper --out results/paper --fresh

## Regenerate every committed result in results/paper/ (all paper studies, reports).
paper bless: build
	$(TBI) paper --out results/paper --fresh --all

## Every test (release-optimised test profile), the Slurm integration test on a real
## single-node cluster and the report in headless Chromium (both installed by scripts/,
## skipped only when impossible), the Python package's tests (in the project's .venv), then
## the built-in validation table.
test: build
	$(CARGO) test --release --workspace
	scripts/slurm-test.sh
	scripts/browser-test.sh
	scripts/python-test.sh
	$(TBI) validate

## Build the Python package `tbi` (abi3 wheel, maturin) and install it into .venv.
python:
	scripts/python-env.sh

## Only the Python package's tests.
python-test:
	scripts/python-test.sh

## The committed EN 1991-2 examples (docs/en1991.md), run afresh: a 20 m prestressed-concrete
## span with two interaction trains, a series of three 25 m spans, a deck continuous over two
## 30 m spans, each at 300 km/h (their verdicts are FAILs, exit 1: that is the examples'
## result, not an error).
en1991-examples: build
	rm -rf results/en1991_psc20 results/en1991_series_3x25m results/en1991_continuous_2x30m
	$(TBI) en1991 examples/en1991/psc_20m.json --line-speed-km-h 300 \
	    --bridge-type prestressed-concrete --mass-kg-m 13500,16500 \
	    --train Eurostar --train AVE-S103 --out results/en1991_psc20 --quiet || [ $$? -eq 1 ]
	$(TBI) en1991 examples/en1991/series_3x25m.json --line-speed-km-h 300 \
	    --bridge-type prestressed-concrete --out results/en1991_series_3x25m --quiet || [ $$? -eq 1 ]
	$(TBI) en1991 examples/en1991/continuous_2x30m.json --line-speed-km-h 300 \
	    --bridge-type prestressed-concrete --out results/en1991_continuous_2x30m --quiet \
	    || [ $$? -eq 1 ]
	for d in results/en1991_psc20 results/en1991_series_3x25m results/en1991_continuous_2x30m; do \
	    printf 'jobs.jsonl\ntimings.jsonl\nsummary.json\nsummary.csv\n' > $$d/.gitignore; done

## The former name of en1991-examples.
en1991-example: en1991-examples

## The committed network screen (docs/screen.md): 30 bridges × 20 generated formations and
## the library trains at 250 km/h (some pairs fail, exit 1: that is the example's result).
screen-example: build
	rm -rf examples/screen/results
	$(TBI) screen --bridges examples/screen/bridges.csv --trains examples/screen/trains.csv \
	    $(foreach t,HSLM-A1 HSLM-A2 HSLM-A3 HSLM-A4 HSLM-A5 HSLM-A6 HSLM-A7 HSLM-A8 HSLM-A9 HSLM-A10 ICE-2 Talgo-350 AVE-S103 Eurostar Shinkansen,--train $(t)) \
	    --line-speed-km-h 250 --out examples/screen/results -q || [ $$? -eq 1 ]

## The committed adaptive Monte Carlo example (docs/uncertainty.md): the paper's bridge on a
## class-4 track at 60 and 80 m/s with its mass and damping uncertain, to a stated confidence.
uncertainty-example: build
	rm -rf results/uncertainty_paper_class4
	$(TBI) run studies/uncertainty/paper_class4_mass_damping.json --out results/uncertainty_paper_class4 --quiet

## Only the Slurm integration test.
slurm-test: build
	scripts/slurm-test.sh

## Performance figures of the README (bench binary, `dist` profile; prints its figures;
## BENCH_ARGS="--solver" for the paper-case lines only).
bench:
	$(CARGO) run --profile dist -p tbi-study --bin tbi-bench -- $(BENCH_ARGS)

## The 1 210-passage HSLM sweep of docs/performance.md on one thread (three runs).
bench-sweep:
	scripts/bench-sweep.sh

lint: fmt-check clippy

fmt:
	$(CARGO) fmt --all

fmt-check:
	$(CARGO) fmt --all -- --check

clippy:
	$(CARGO) clippy --workspace --all-targets --release -- -D warnings

## The API docs of every crate, warnings (broken links, bad examples) as errors.
doc:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --workspace --release

validate: build
	$(TBI) validate
