# compare.awk -- collocation statistics (PCM CSV) against a sampling run's
# 95% confidence intervals (MC or LHS CSV), point by point on the common
# output grid, for t >= from.  Usage:
#   awk -F, -v from=0.02 -v sig='v(vdc)' -f compare.awk pcm.csv mc.csv
# Prints: points, % of points with the PCM mean inside [mean_lo95, mean_hi95],
# % with the PCM std inside [std_lo95, std_hi95], and the largest
# |PCM - MC| in units of the interval's half-width (for mean and std).
# Differences below 1e-5 of the signal's peak |mean| count as agreement:
# that is the solver's tolerance (ipsim's absolute-tolerance floor is 1e-6
# of each unknown's largest value), e.g. the microampere wiggle of a phase
# current while its diodes are off, where the MC interval is 1e-7 A wide.
FNR == 1 {
  for (i = 1; i <= NF; i++) col[FILENAME, $i] = i
  next
}
FILENAME == ARGV[1] {
  t[FNR] = $1; pm[FNR] = $(col[FILENAME, "mean(" sig ")"]); ps[FNR] = $(col[FILENAME, "std(" sig ")"])
  a = pm[FNR] < 0 ? -pm[FNR] : pm[FNR]; if (a > peak) peak = a
  next
}
{
  if ($1 + 0 < from + 0) next
  if ($1 != t[FNR]) { print "grids differ at line " FNR; exit 1 }
  f = FILENAME
  m = $(col[f, "mean(" sig ")"]); lo = $(col[f, "mean_lo95(" sig ")"]); hi = $(col[f, "mean_hi95(" sig ")"])
  s = $(col[f, "std(" sig ")"]); slo = $(col[f, "std_lo95(" sig ")"]); shi = $(col[f, "std_hi95(" sig ")"])
  n++
  tol = 1e-5 * peak
  if (pm[FNR] >= lo - tol && pm[FNR] <= hi + tol) inm++
  if (ps[FNR] >= slo - tol && ps[FNR] <= shi + tol) ins++
  hw = (hi - lo) / 2; d = pm[FNR] - m; if (d < 0) d = -d
  if (d > tol && hw > 0 && d / hw > wm) wm = d / hw
  hw = (shi - slo) / 2; d = ps[FNR] - s; if (d < 0) d = -d
  if (d > tol && hw > 0 && d / hw > ws) ws = d / hw
}
END {
  if (n) printf "%-8s %5d points: mean inside %5.1f %%, std inside %5.1f %%; max |PCM-MC|/half-width: mean %.2f, std %.2f\n",
    sig, n, 100 * inm / n, 100 * ins / n, wm, ws
}
