#!/bin/sh
# Install the system libraries Qt needs ($LIBS, Debian/Ubuntu names) when any is missing:
# with apt-get when running as root, otherwise print the exact command and stop.
command -v dpkg-query >/dev/null 2>&1 || exit 0   # not Debian/Ubuntu: nothing we can check
missing=""
for lib in $LIBS; do
    dpkg-query -W -f='${Status}' "$lib" 2>/dev/null | grep -q "install ok installed" \
        || missing="$missing $lib"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = "0" ]; then
    echo "Installing Qt system libraries:$missing"
    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing
else
    echo "Qt needs system libraries that are missing. Install them with:"
    echo "    sudo apt-get install -y$missing"
    echo "then run make again."
    exit 1
fi
