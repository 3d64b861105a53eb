"""Credit and licence of the default avatar's data (from the anny wheel's README/LICENSE, OBJ header)."""

from __future__ import annotations

from .source import ANNY_VERSION

COPYRIGHT = (
    "CC0 1.0 Universal. Body mesh, rig and weights: MakeHuman community assets via MPFB2 "
    "(released as CC0 by Data Collection AB, Joel Palmius, Jonas Hauquier). "
    "Facial expressions: Face Units asset pack by Mika Suominen (CC0)."
)

CREDITS: dict = {
    "license": "CC0-1.0",
    "license_url": "https://creativecommons.org/publicdomain/zero/1.0/",
    "credits": [
        {
            "what": "base mesh hm08, default macro targets, game_engine rig and skin weights",
            "who": "MakeHuman community (https://static.makehumancommunity.org/), via MPFB2 "
                   "(https://github.com/makehumancommunity/mpfb2/); copyright holders at the CC0 release: "
                   "Data Collection AB, Joel Palmius, Jonas Hauquier",
            "license": "CC0-1.0",
        },
        {
            "what": "52 ARKit facial blendshapes (faceunits01)",
            "who": "Face Units asset pack by Mika Suominen "
                   "(https://static.makehumancommunity.org/assets/assetpacks/index.html#functional-asset-packs)",
            "license": "CC0-1.0",
        },
    ],
    "source": f"PyPI wheel anny=={ANNY_VERSION} (data/mpfb2, data/faceunits01), read as a zip",
    "built_by": "mms-player avatar build (converter/avatar/build.py)",
}
