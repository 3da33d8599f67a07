# Noto Sans χ and ν with Ubuntu-Light's vertical metrics, for the app (see assets/fonts/README.md).
# Usage: make-chi-nu.py NotoSans-Figures.ttf Ubuntu-Light.ttf NotoSans-ChiNu.ttf
import sys
from fontTools.ttLib import TTFont
from fontTools import subset
src, ubuntu, out = sys.argv[1:4]
opts = subset.Options()
opts.layout_features = []
opts.hinting = False
opts.desubroutinize = True
font = TTFont(src)
sub = subset.Subsetter(opts)
sub.populate(unicodes=[0x03BD, 0x03C7])
sub.subset(font)
u = TTFont(ubuntu)
assert font["head"].unitsPerEm == u["head"].unitsPerEm
for attr in ("ascent", "descent", "lineGap"):
    setattr(font["hhea"], attr, getattr(u["hhea"], attr))
for attr in ("sTypoAscender", "sTypoDescender", "sTypoLineGap", "usWinAscent", "usWinDescent"):
    setattr(font["OS/2"], attr, getattr(u["OS/2"], attr))
font["OS/2"].fsSelection &= ~(1 << 7)  # hhea metrics, as Ubuntu-Light
font.save(out)
