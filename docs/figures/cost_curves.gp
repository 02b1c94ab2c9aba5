# The cost curves of docs/results.md ("Cost curves, re-measured"), numbers as measured there (quiet machine).
#   gnuplot docs/figures/cost_curves.gp   (from the repository root; writes docs/figures/cost_curves.png)
$keypoints << EOD
# keypoints/image  frame_cpu_ms  describe_ms  circular_ms  stereo_ms  detect_ms
500    3.72  0.875  1.270  0.331  1.300
1000   7.43  1.464  3.943  0.811  1.248
2000  13.9   2.427  8.402  1.827  1.246
4000  32.1   4.491 22.265  4.171  1.191
EOD
$size << EOD
# scale  frame_cpu_ms
1.0  11.7
1.5  14.7
2.0  16.4
EOD
$window << EOD
# K  Minstructions_per_Refine  residuals
2     4.41   1010
5    15.19   2555
10   41.33   5106
20  119.01  10220
EOD
set terminal pngcairo size 1500,450 font ",10" noenhanced
set output "docs/figures/cost_curves.png"
set multiplot layout 1,3
set grid
set key top left
set title "Frontend, one thread, bucketing off (KITTI 06)"
set xlabel "keypoints per image"
set ylabel "ms per frame (CPU total; stages wall)"
set logscale xy
plot $keypoints u 1:2 w lp lw 2 t "frame CPU", "" u 1:3 w lp t "describe", "" u 1:4 w lp t "circular", \
     "" u 1:5 w lp t "stereo", "" u 1:6 w lp t "detect"
unset logscale
set title "Frontend, one thread, default options (KITTI 06 upscaled)"
set xlabel "image scale"
set ylabel "CPU ms per frame"
plot $size u 1:2 w lp lw 2 t "frame CPU"
set title "Sliding window, built-in solver, 3 iterations (solvers_bench, callgrind)"
set xlabel "K (frames)"
set ylabel "million instructions per Refine()"
plot $window u 1:2 w lp lw 2 t "Refine()", "" u 1:($3*15.19/2555) w l dt 2 t "linear in residuals (K=5 rate)"
unset multiplot
