#!/usr/bin/env bash
# Keeps docker/ in step with the scripts (no Docker engine runs here to build the image):
# 1. every shared library the built server links comes from a package in scripts/setup.sh's
#    runtime list (or from the base image's essential packages), so the image's last stage,
#    which installs only that list, can run it;
# 2. the Dockerfile installs with scripts/setup.sh in both stages and serves on the port its
#    health check asks.
#   check_runtime_deps.sh PINGPONG_BINARY REPO_ROOT
set -euo pipefail
bin="$1"
root="$2"
runtime=$(sed -n 's/^RUNTIME_PACKAGES=(\(.*\))$/\1/p' "$root/scripts/setup.sh")
[[ -n "$runtime" ]] || { echo "no RUNTIME_PACKAGES=(…) line in scripts/setup.sh"; exit 1; }
# The runtime list with what apt installs with it (their dependencies), and what
# debian:bookworm-slim has anyway: libc6, libgcc-s1, libstdc++6 (apt needs it), zlib1g.
# shellcheck disable=SC2086
deps=$(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
         --no-replaces --no-enhances $runtime 2>/dev/null | grep -E '^[a-z0-9]' | sed 's/:.*//' | sort -u | tr '\n' ' ')
allowed=" $runtime $deps libc6 libgcc-s1 libstdc++6 zlib1g "
fail=0
while read -r lib path; do
  [[ -z "$path" || "$path" == "not" ]] && { echo "unresolved library: $lib"; fail=1; continue; }
  # A sanitized test build links the sanitizers' runtimes; the image's release build does not.
  [[ "$lib" =~ ^lib(asan|ubsan|lsan|tsan)\. ]] && continue
  real=$(readlink -f "$path")
  pkg=$(dpkg -S "$real" 2>/dev/null | head -1 | cut -d: -f1) || true
  [[ -z "$pkg" ]] && pkg=$(dpkg -S "$path" 2>/dev/null | head -1 | cut -d: -f1) || true
  if [[ -z "$pkg" ]]; then
    echo "no package owns $path ($lib)"; fail=1
  elif [[ "$allowed" != *" $pkg "* ]]; then
    echo "$lib comes from $pkg, which the runtime stage does not install (add it to RUNTIME_PACKAGES)"
    fail=1
  fi
done < <(ldd "$bin" | awk '/=>/ {print $1, $3} /^\t\/lib/ {next}')
df="$root/docker/Dockerfile"
grep -q 'bash scripts/setup.sh' "$df" || { echo "the build stage does not use scripts/setup.sh"; fail=1; }
grep -q 'PINGPONG_SETUP=runtime bash /tmp/setup.sh' "$df" || { echo "the runtime stage does not use scripts/setup.sh"; fail=1; }
grep -q 'EXPOSE 8080' "$df" && grep -q '127.0.0.1:8080/api/health' "$df" \
  && grep -q '"--port", "8080"' "$df" || { echo "port, EXPOSE and health check disagree"; fail=1; }
grep -q 'dockerfile: docker/Dockerfile' "$root/docker/compose.yaml" || { echo "compose.yaml does not build docker/Dockerfile"; fail=1; }
((fail == 0)) && echo "docker runtime dependencies: ok ($(ldd "$bin" | grep -c '=>') libraries)"
exit $fail
