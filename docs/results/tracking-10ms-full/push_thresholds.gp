$d0_0 << EOD
0 2.03310451
1 1.05198951
2 0.974976833
3 1.19409788
4 1.46246525
5 1.79114681
6 1.83711731
7 1.61848385
8 1.70262802
EOD
$d0_1 << EOD
0 1.98222979
1 1.19409788
2 1.07898923
3 1.32148653
4 1.57798426
5 0.903602004
6 1.70262802
7 1.61848385
8 1.0256654
EOD
$d0_2 << EOD
0 2.03310451
1 1.22474487
2 1.19409788
3 1.39018996
4 1.79114681
5 1.88426765
6 1.74632665
7 1.61848385
8 2.08528494
EOD
$d0_3 << EOD
0 2.03310451
1 1.22474487
2 1.22474487
3 1.5
4 1.53849809
5 1.88426765
6 1.70262802
7 1.61848385
8 2.13880461
EOD
$d1_0 << EOD
0 2.03310451
1 1.46246525
2 1.74632665
3 1.83711731
4 1.61848385
5 1
6 1.22474487
7 1.46246525
8 1
EOD
$d1_1 << EOD
0 1.98222979
1 1.10668192
2 0.926793307
3 1.70262802
4 1.61848385
5 1.07898923
6 1.32148653
7 1.66002288
8 1.10668192
EOD
$d1_2 << EOD
0 2.03310451
1 2.19369787
2 1.88426765
3 1.74632665
4 1.61848385
5 1.19409788
6 1.39018996
7 1.61848385
8 1.16421777
EOD
$d1_3 << EOD
0 2.03310451
1 1.46246525
2 1.83711731
3 1.70262802
4 1.61848385
5 1.19409788
6 1.46246525
7 1.74632665
8 1.19409788
EOD
$d2_0 << EOD
0 1.32148653
1 1.46246525
2 1.16421777
3 1.19409788
4 1.74632665
5 1.16421777
6 1.16421777
7 1.61848385
8 1.5
EOD
$d2_1 << EOD
0 1.39018996
1 1.5
2 1.28841875
3 1.46246525
4 1.79114681
5 1.28841875
6 1.46246525
7 1.74632665
8 1.42586974
EOD
$d2_2 << EOD
0 1.39018996
1 1.57798426
2 1.39018996
3 1.61848385
4 1.79114681
5 1.39018996
6 1.57798426
7 1.79114681
8 1.57798426
EOD
$d2_3 << EOD
0 1.42586974
1 1.57798426
2 1.42586974
3 1.57798426
4 1.74632665
5 1.42586974
6 1.57798426
7 1.74632665
8 1.57798426
EOD
$d3_0 << EOD
0 1.28841875
1 1.10668192
2 1.39018996
3 1.46246525
4 1.22474487
5 1.39018996
6 1.5
7 1.16421777
8 1.07898923
EOD
$d3_1 << EOD
0 1.32148653
1 1.35540301
2 1.42586974
3 1.53849809
4 1.28841875
5 1.42586974
6 1.53849809
7 1.28841875
8 1.28841875
EOD
$d3_2 << EOD
0 1.32148653
1 1.28841875
2 1.35540301
3 1.5
4 1.32148653
5 1.32148653
6 1.5
7 1.32148653
8 1.25617843
EOD
$d3_3 << EOD
0 1.28841875
1 1.32148653
2 1.28841875
3 1.46246525
4 1.32148653
5 1.28841875
6 1.46246525
7 1.28841875
8 1.22474487
EOD
set terminal pngcairo size 1200,900 font "sans,10"
set output "docs/results/tracking-10ms-full/push_thresholds.png"
set grid
set key top left
set multiplot layout 2,2 title "Largest push survived (0.1 s at the trunk, walking 0.1,0,0 m/s,m/s,rad/s; bisection to 5 %)"
set title "push +y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d0_0 using 1:2 with linespoints title "preview", $d0_1 using 1:2 with linespoints title "gyro", $d0_2 using 1:2 with linespoints title "fuzzy", $d0_3 using 1:2 with linespoints title "lqr"
set title "push -y"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d1_0 using 1:2 with linespoints title "preview", $d1_1 using 1:2 with linespoints title "gyro", $d1_2 using 1:2 with linespoints title "fuzzy", $d1_3 using 1:2 with linespoints title "lqr"
set title "push +x"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d2_0 using 1:2 with linespoints title "preview", $d2_1 using 1:2 with linespoints title "gyro", $d2_2 using 1:2 with linespoints title "fuzzy", $d2_3 using 1:2 with linespoints title "lqr"
set title "push -x"
set xlabel "gait phase at the push"
set ylabel "impulse survived (N s)"
set xtics rotate by -30 noenhanced ("standing" 0, "double_support" 1, "ss_left_early" 2, "ss_left_mid" 3, "ss_left_late" 4, "ss_right_early" 5, "ss_right_mid" 6, "ss_right_late" 7, "paper" 8)
set xrange [-0.5:8.5]
set yrange [0:*]
plot $d3_0 using 1:2 with linespoints title "preview", $d3_1 using 1:2 with linespoints title "gyro", $d3_2 using 1:2 with linespoints title "fuzzy", $d3_3 using 1:2 with linespoints title "lqr"
unset multiplot
