#!/usr/bin/env bash
# Install flatloft as a systemd service (run as root from the repository's root):
#   deploy/install.sh            build, install, create user/folders, enable and start
# Uninstall: systemctl disable --now flatloft; remove the files listed below.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked
install -Dm755 target/release/flatloft            /usr/local/bin/flatloft
install -Dm644 deploy/flatloft.service            /etc/systemd/system/flatloft.service
install -Dm644 deploy/flatloft.sysusers           /usr/lib/sysusers.d/flatloft.conf
install -Dm644 deploy/flatloft.tmpfiles           /usr/lib/tmpfiles.d/flatloft.conf
install -Dm644 README.md                          /usr/local/share/doc/flatloft/README.md
# keep an edited config
[ -e /etc/flatloft/flatloft.toml ] || install -Dm644 deploy/flatloft.toml /etc/flatloft/flatloft.toml
install -d /etc/flatloft/profiles
systemd-sysusers
systemd-tmpfiles --create /usr/lib/tmpfiles.d/flatloft.conf
systemctl daemon-reload
systemctl enable --now flatloft
systemctl --no-pager status flatloft || true
