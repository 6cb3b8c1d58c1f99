#!/usr/bin/env bash
# Install headless Chromium and its WebDriver from Debian, for tests/report_check.py (the
# browser check of the Snakemake report). Non-interactive and idempotent: does nothing when
# both /usr/bin/chromium and /usr/bin/chromedriver already exist.
#
# Usage: .ci/install_browser.sh        (as root, or with sudo available)
set -euo pipefail

if [[ -x /usr/bin/chromium && -x /usr/bin/chromedriver ]]; then
    echo "install_browser: chromium and chromedriver already installed, nothing to do"
    exit 0
fi

SUDO=""
if [[ "$(id -u)" -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
        SUDO="sudo"
    else
        echo "install_browser: need root (or sudo) to apt-get install chromium" >&2
        exit 1
    fi
fi

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends chromium chromium-driver

/usr/bin/chromium --version
/usr/bin/chromedriver --version
