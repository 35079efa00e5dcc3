# lumx bsdf: T (and R) matrices from BSDF XML, plain glazing, bad input.
0 | Usage: lumx bsdf | $LUMX bsdf --help
2 | expected FILE.xml and OUT | $LUMX bsdf $FIX/ok-nine-front.xml
2 | --reflection: expected room or outside | $LUMX bsdf --reflection front $FIX/ok-nine-front.xml x.lmx
2 | --glazing: expected a transmittance | $LUMX bsdf --glazing 1.2 x.lmx
2 | the most a lossless pane of index 1.52 transmits | $LUMX bsdf --glazing 0.95 x.lmx
2 | --xml and --index go with --glazing | $LUMX bsdf --index 1.6 $FIX/ok-nine-front.xml x.lmx
2 | is parallel to the normal | $LUMX bsdf --normal 0,0,1 --up 0,0,2 $FIX/ok-nine-front.xml x.lmx
# the axes carry the basis and the window frame (default: Radiance's kbinS)
0 | rows:        klems custom (9 bins) normal=0,1,0 up=0,0,1 | $LUMX bsdf $FIX/ok-nine-front.xml t.lmx && $LUMX info t.lmx
0 | meta.bsdf    transmission Visible (reciprocity) | $LUMX bsdf $FIX/ok-nine-back.xml t.lmx && $LUMX info t.lmx
0 | meta.bsdf    transmission Solar (reciprocity) | $LUMX bsdf --solar $FIX/ok-nine-back.xml t.lmx && $LUMX info t.lmx
0 | meta.bsdf    reflection room side Visible | $LUMX bsdf --reflection room $FIX/ok-nine-back.xml t.lmx && $LUMX info t.lmx
0 | normal=-1,0,0 up=0,0,1 | $LUMX bsdf --normal -1,0,0 $FIX/ok-nine-front.xml t.lmx && $LUMX info t.lmx
0 | normal=0,0,-1 up=0,1,0 | $LUMX bsdf --normal 0,0,-1 $FIX/ok-nine-front.xml t.lmx && $LUMX info t.lmx
0 | units:       coefficient | $LUMX bsdf $FIX/ok-nine-front.xml t.mtx && $LUMX info t.mtx
0 | Visible  Transmission Back  9 x 9 (out lumx/Nine, in lumx/Nine), line 40 | $LUMX bsdf --list $FIX/ok-nine-back.xml
# glazing: T, its XML, and the XML read back gives the same T
0 | same | $LUMX bsdf --glazing 0.8 --xml pane.xml g.lmx && $LUMX bsdf pane.xml g2.lmx && $LUMX cmp --exact g.lmx g2.lmx
0 | dimensions:  41 x 41 x 3 | $LUMX bsdf --glazing 0.7 --index 1.6 --basis quarter g.lmx && $LUMX info g.lmx
0 | Visible  Reflection Back    145 x 145 | $LUMX bsdf --glazing 0.8 --xml pane.xml g.lmx && $LUMX bsdf --list pane.xml
# a BSDF XML is known by its content, as every format: any name, stdin, a
# !command; as an operand it takes its neighbour's window frame (-1,0,0 here)
0 | same | K='klems basis=9 normal=-1,0,0 up=0,0,1'; $LUMX gen --shape 4x9 --cols "$K" v.lmx && $LUMX bsdf --normal -1,0,0 $FIX/ok-nine-front.xml t.lmx && $LUMX matmul v.lmx t.lmx -o c.lmx && cp $FIX/ok-nine-front.xml t.dat && $LUMX matmul v.lmx t.dat -o d.lmx && $LUMX cmp --exact d.lmx c.lmx && $LUMX matmul v.lmx - -o e.lmx < t.dat && $LUMX cmp --exact e.lmx c.lmx && $LUMX matmul v.lmx "!cat t.dat" | $LUMX cmp --exact - c.lmx
0 | format:      BSDF XML (as its Klems matrix) | $LUMX info - < $FIX/ok-nine-back.xml
0 | same | cp $FIX/ok-nine-front.xml t && $LUMX convert t t.lmx && $LUMX bsdf $FIX/ok-nine-front.xml b.lmx && $LUMX cmp --exact t.lmx b.lmx
# bad input: file, line, exit 1, no output left behind
1 | bsdf-count-mismatch.xml: line 40: ScatteringData has 80 values, its bases need 81 (9 outgoing x 9 incident) | $LUMX bsdf $FIX/bsdf-count-mismatch.xml x.lmx
1 | bsdf-not-numeric.xml: line 41: ScatteringData value 1 is not a number: "0.1x" | $LUMX bsdf $FIX/bsdf-not-numeric.xml x.lmx
1 | bsdf-malformed.xml: line 39: malformed XML | $LUMX bsdf $FIX/bsdf-malformed.xml x.lmx
1 | no Visible transmission block | $LUMX bsdf $FIX/bsdf-no-transmission.xml x.lmx
1 | the matrix method needs a Klems basis | $LUMX bsdf $FIX/bsdf-tensortree.xml x.lmx
1 | layer 2 asked for, the file has 1 | $LUMX bsdf --layer 2 $FIX/ok-nine-front.xml x.lmx
1 | line 1: malformed XML: Start tag expected | $LUMX bsdf $FIX/ok-ascii-2x3.mtx x.lmx
1 | no-such.xml | $LUMX bsdf no-such.xml x.lmx
1 | bsdf-malformed.xml: line 39: malformed XML | echo keep > gone.lmx && $LUMX bsdf $FIX/bsdf-malformed.xml gone.lmx
1 | line 62: ScatteringData value 23 (4.74e+72) is implausibly large | $LUMX bsdf --solar $FIX/bsdf-value-too-large.xml x.lmx
