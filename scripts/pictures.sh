#!/usr/bin/env bash
# Makes the pictures the README shows, into docs/pictures/: the microscope and
# supervisor views at the end of the scripted craniotomy on ch2 (the run.sh job), the
# scripted cut of the vessel bleeding and after it was sealed, and
# the head unlit, under the coaxial light and under a light from the side; and the
# microscope window and the supervisor console under Xvfb. Needs mricron-data and xvfb
# (scripts/install-deps.sh installs both).
set -euo pipefail
cd "$(dirname "$0")/.."
ch2=/usr/share/mricron/templates/ch2.nii.gz
mask=/usr/share/mricron/templates/ch2bet.nii.gz
[[ -f $ch2 ]] || { echo "pictures.sh: $ch2 is missing: install mricron-data" >&2; exit 2; }
scripts/build.sh build  # as configured: a developer's test build keeps its tests
out=docs/pictures
mkdir -p "$out" build/pictures
build/rt/microsim run --headless --quiet --output build/pictures
cp build/pictures/microscope.png "$out/craniotomy_microscope.png"
cp build/pictures/supervisor.png "$out/craniotomy_supervisor.png"
view=(--brain-mask "$mask" --tumour 120,130,122,10 --tf config/tf/opaque.json --size 320x320 --azimuth 30 --elevation 25 --frames 1)
build/rt/microsim render "$ch2" "${view[@]}" --shading off -o "$out/head_unlit.png"
build/rt/microsim render "$ch2" "${view[@]}" -o "$out/head_lit.png"
build/rt/microsim render "$ch2" "${view[@]}" --light 60,30 -o "$out/head_light_60_30.png"
# The cut vessel: its burr hole full of blood 25.5 s in, and the field after the bipolar
# sealed it and the aspirator cleared it (config/probe/bleeding_ch2.json).
build/rt/microsim run --headless --quiet --probe-script config/probe/bleeding_ch2.json --seconds 25.5 --output build/pictures/bleed
cp build/pictures/bleed/microscope.png "$out/bleeding_microscope.png"
build/rt/microsim run --headless --quiet --probe-script config/probe/bleeding_ch2.json --output build/pictures/sealed
cp build/pictures/sealed/microscope.png "$out/bleeding_sealed.png"
# The two screens, 60 s into the same session, as the trainee and the instructor see them.
xvfb-run -a -s "-screen 0 2600x1400x24" build/rt/microsim run --quiet --seconds 60 \
  --results build/pictures/results.sqlite --screenshot build/pictures/screens
cp build/pictures/screens/microscope.png "$out/screens_microscope.png"
cp build/pictures/screens/console.png "$out/screens_console.png"
echo "pictures in $out/"
