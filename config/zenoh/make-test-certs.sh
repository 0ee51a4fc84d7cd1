#!/usr/bin/env bash
# Test certificates for the router's TLS listener: a throwaway CA and a server certificate for
# localhost / 127.0.0.1 (and any names given), signed by it. For trying TLS and for the tests,
# not for production: use your organisation's CA there.
#   config/zenoh/make-test-certs.sh DIR [DNS_NAME_OR_IP...]
# writes DIR/ca.pem, DIR/ca-key.pem, DIR/server.pem, DIR/server-key.pem.
set -euo pipefail
dir="${1:?usage: make-test-certs.sh DIR [DNS_NAME_OR_IP...]}"
shift
command -v openssl >/dev/null || { echo "make-test-certs: openssl not found (Debian: apt install openssl)" >&2; exit 1; }
mkdir -p "$dir"
san="DNS:localhost,IP:127.0.0.1"
for name in "$@"; do
  if [[ "$name" =~ ^[0-9.]+$ ]]; then san="$san,IP:$name"; else san="$san,DNS:$name"; fi
done
openssl req -x509 -newkey rsa:2048 -nodes -days 30 -subj "/CN=Watching Window test CA" \
  -keyout "$dir/ca-key.pem" -out "$dir/ca.pem" 2>/dev/null
openssl req -newkey rsa:2048 -nodes -subj "/CN=ww-router" \
  -keyout "$dir/server-key.pem" -out "$dir/server.csr" 2>/dev/null
printf 'subjectAltName=%s\nbasicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth\n' "$san" \
  > "$dir/server.ext"
openssl x509 -req -in "$dir/server.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca-key.pem" -CAcreateserial \
  -days 30 -extfile "$dir/server.ext" -out "$dir/server.pem" 2>/dev/null
rm -f "$dir/server.csr" "$dir/server.ext" "$dir/ca.srl"
echo "make-test-certs: $dir/ca.pem, $dir/server.pem, $dir/server-key.pem ($san)"
