# The cost curves of docs/results.md ("Cost curves after the fourth round"), numbers as measured there (quiet machine).
#   gnuplot docs/figures/cost_curves.gp   (from the repository root; writes docs/figures/cost_curves.png)
$keypoints << EOD
# keypoints/image  frame_cpu_ms  describe_ms  circular_ms  stereo_ms  detect_ms
500    3.13  0.725  0.948  0.281  1.195
1000   6.62  1.195  3.377  0.739  1.341
2000  13.6   2.304  8.257  1.687  1.501
4000  30.7   4.240 22.249  3.748  1.452
EOD
$size << EOD
# scale  frame_cpu_ms
1.0   9.60
1.5  13.3
2.0  14.1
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
