# The release of the Python package lumen-rt: one abi3 wheel per platform (CPython 3.9 and
# later), an sdist, and trusted publishing to PyPI. It runs only when the project pushes a
# release tag (v0.1.0, ...): the project's CI is .ci/run, which builds and checks the Linux
# x86_64 wheel on its own machine and never runs this file (docs/python.md, "Installing").
name: release

on:
  push:
    tags:
      - "v*"

permissions:
  contents: read

jobs:
  linux:
    runs-on: ubuntu-latest
    strategy:
      matrix:
        target: [x86_64, aarch64]
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.12"
      # Built in the manylinux_2_28 containers (glibc 2.28: RHEL 8 and its clones); aarch64
      # is cross-compiled there. auditwheel runs inside maturin and refuses a newer symbol.
      - uses: PyO3/maturin-action@v1
        with:
          working-directory: python
          target: ${{ matrix.target }}
          manylinux: "2_28"
          args: --release --out dist
      - name: Install the wheel without Rust and run the example
        if: matrix.target == 'x86_64'
        shell: bash
        run: |
          python -m venv /tmp/venv
          /tmp/venv/bin/pip install --only-binary :all: python/dist/lumen_rt-*.whl
          cd /tmp && /tmp/venv/bin/python "$GITHUB_WORKSPACE/python/examples/light_sweep.py" -o sweep.png --frames 4
      - uses: actions/upload-artifact@v6
        with:
          name: wheel-linux-${{ matrix.target }}
          path: python/dist

  macos:
    runs-on: macos-latest
    strategy:
      matrix:
        target: [x86_64, aarch64]
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.12"
      - uses: PyO3/maturin-action@v1
        with:
          working-directory: python
          target: ${{ matrix.target }}
          args: --release --out dist
      - name: Install the wheel and run the example
        if: matrix.target == 'aarch64'
        shell: bash
        run: |
          python -m venv /tmp/venv
          /tmp/venv/bin/pip install --only-binary :all: python/dist/lumen_rt-*.whl
          cd /tmp && /tmp/venv/bin/python "$GITHUB_WORKSPACE/python/examples/light_sweep.py" -o sweep.png --frames 4
      - uses: actions/upload-artifact@v6
        with:
          name: wheel-macos-${{ matrix.target }}
          path: python/dist

  windows:
    runs-on: windows-latest
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.12"
          architecture: x64
      - uses: PyO3/maturin-action@v1
        with:
          working-directory: python
          target: x64
          args: --release --out dist
      - name: Install the wheel and run the example
        shell: bash
        run: |
          python -m venv venv
          venv/Scripts/pip install --only-binary :all: python/dist/lumen_rt-*.whl
          venv/Scripts/python python/examples/light_sweep.py -o sweep.png --frames 4
      - uses: actions/upload-artifact@v6
        with:
          name: wheel-windows-x64
          path: python/dist

  sdist:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v6
      # The tag names the version the package says it is (the workspace's, in Cargo.toml).
      - name: The tag matches the version
        shell: bash
        run: |
          version=$(sed -n 's/^version = "\(.*\)"$/\1/p' Cargo.toml | head -n 1)
          test "v$version" = "$GITHUB_REF_NAME" || { echo "tag $GITHUB_REF_NAME, version $version"; exit 1; }
      - uses: PyO3/maturin-action@v1
        with:
          working-directory: python
          command: sdist
          args: --out dist
      - uses: actions/upload-artifact@v6
        with:
          name: sdist
          path: python/dist

  publish:
    needs: [linux, macos, windows, sdist]
    runs-on: ubuntu-latest
    # PyPI's trusted publishing: the project's PyPI settings name this repository, this file
    # and the environment; no token is stored anywhere.
    environment:
      name: pypi
      url: https://pypi.org/project/lumen-rt/
    permissions:
      id-token: write
    steps:
      - uses: actions/download-artifact@v7
        with:
          path: dist
          merge-multiple: true
      - uses: pypa/gh-action-pypi-publish@release/v1
        with:
          packages-dir: dist
