#!/usr/bin/env bash
# Installs what the tests need on a fresh machine, then runs them. Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages: a C and C++ compiler, pdflatex and Octave for the tests of generated code and LaTeX.
need=()
command -v gcc >/dev/null || need+=(gcc)
command -v g++ >/dev/null || need+=(g++)
command -v pdflatex >/dev/null || need+=(texlive-latex-base texlive-latex-recommended)
command -v pdftoppm >/dev/null || need+=(poppler-utils)  # page 1 of two PDFs as PNG, kept in artifacts/
command -v octave >/dev/null || need+=(octave)  # --format octave's files, run (tests/test_targets.py)
[ -f /usr/include/eigen3/Eigen/Core ] || need+=(libeigen3-dev)  # the C++ example of docs/generated-code.md
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
  else
    echo "tests/run.sh: please install ${need[*]} (the tests that need them will be skipped)" >&2
  fi
fi

python3 -m pip install -q --disable-pip-version-check -e '.[test]'
# On every core (pytest-xdist; 2 here: about 10 minutes in place of 20)
exec python3 -m pytest -q -n auto "$@"
