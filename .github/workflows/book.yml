# The course's CI on a hosted runner: .ci/run on a clean checkout (lint, unit tests, every notebook,
# both editions of the book with warnings as errors, the browser test, the quick reproduction), then the
# built book published as a static site. A lecturer who forks the course gets the book online by enabling
# Pages with "GitHub Actions" as the source in the fork's settings.
name: book

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

jobs:
  unit-tests:
    # the oldest and the newest supported Python: the package and its unit tests and doctests
    strategy:
      matrix:
        python: ["3.11", "3.13"]
    runs-on: ubuntu-latest
    container: python:${{ matrix.python }}-bookworm
    steps:
      - uses: actions/checkout@v4
      - run: make unit PYTHON=python

  ci:
    # Debian, as on the course's own machines: its chromium for the browser test (the book's JavaScript
    # is committed in book/_vendor/assets, so no npm)
    needs: unit-tests
    runs-on: ubuntu-latest
    container: python:3.11-bookworm
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - name: chromium
        run: apt-get update -qq && apt-get install -y -qq chromium
      - name: .ci/run
        run: CI=true bash .ci/run
      - uses: actions/upload-pages-artifact@v3
        if: github.event_name == 'push'
        with:
          path: _build/html

  pages:
    if: github.event_name == 'push'
    needs: ci
    runs-on: ubuntu-latest
    permissions:
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
