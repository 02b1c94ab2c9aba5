# The cost curves of docs/results.md ("Speed, issue 15"), numbers as measured there (machine under load).
#   gnuplot docs/figures/cost_curves.gp   (from the repository root; writes docs/figures/cost_curves.png)
$keypoints << EOD
# keypoints/image  frame_cpu_ms  describe_ms  circular_ms  stereo_ms  detect_ms
500   11.5  12.7    7.5   1.7  11.4
1000  19.5  21.3   19.9   4.3  11.7
2000  34.4  51.1   60.1  13.2  24.3
4000  76.4 124.2  206.4  35.8  21.5
EOD
$size << EOD
# scale  frame_cpu_ms
1.0  26.2
1.5  36.3
2.0  39.9
EOD
$window << EOD
# K  Minstructions_per_Refine  residuals
2    51.0   1010
5   133.1   2555
10  295.0   5106
20  698.4  10220
EOD
set terminal pngcairo size 1500,450 font ",10" noenhanced
set output "docs/figures/cost_curves.png"
set multiplot layout 1,3
set grid
set key top left
set title "Frontend, one thread, bucketing off (KITTI 06)"
set xlabel "keypoints per image"
set ylabel "ms per frame (CPU total; stages wall, under load)"
set logscale xy
plot $keypoints u 1:2 w lp lw 2 t "frame CPU", "" u 1:3 w lp t "describe", "" u 1:4 w lp t "circular", \
     "" u 1:5 w lp t "stereo", "" u 1:6 w lp t "detect"
unset logscale
set title "Frontend, one thread, default options (KITTI 06 upscaled)"
set xlabel "image scale"
set ylabel "CPU ms per frame"
plot $size u 1:2 w lp lw 2 t "frame CPU"
set title "Sliding window, 3 iterations (solvers_bench, callgrind)"
set xlabel "K (frames)"
set ylabel "million instructions per Refine()"
plot $window u 1:2 w lp lw 2 t "Refine()", "" u 1:($3*133.1/2555) w l dt 2 t "linear in residuals (K=5 rate)"
unset multiplot
