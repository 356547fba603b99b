$d0_0 << EOD
0 2.03310451
1 1.05198951
2 0.974976833
3 1.25617843
4 1.74632665
5 1.74632665
6 1.70262802
7 1.5
8 1.42586974
EOD
$d0_1 << EOD
0 1.98222979
1 1.16421777
2 1.05198951
3 1.32148653
4 1.57798426
5 1.5
6 1.61848385
7 1.53849809
8 0.950579825
EOD
$d0_2 << EOD
0 2.03310451
1 1.22474487
2 1.19409788
3 1.46246525
4 1.57798426
5 1.88426765
6 1.57798426
7 1.53849809
8 2.08528494
EOD
$d0_3 << EOD
0 2.03310451
1 1.22474487
2 1.19409788
3 1.46246525
4 1.79114681
5 1.88426765
6 1.57798426
7 1.53849809
8 2.19369787
EOD
$d1_0 << EOD
0 2.03310451
1 1.79114681
2 1.79114681
3 1.70262802
4 1.5
5 1.0256654
6 1.22474487
7 1.46246525
8 1
EOD
$d1_1 << EOD
0 1.98222979
1 0.756723567
2 0.974976833
3 1.61848385
4 1.53849809
5 1.05198951
6 1.28841875
7 1.61848385
8 1.05198951
EOD
$d1_2 << EOD
0 2.03310451
1 1.46246525
2 1.46246525
3 1.57798426
4 1.57798426
5 1.22474487
6 1.46246525
7 1.74632665
8 1.16421777
EOD
$d1_3 << EOD
0 2.03310451
1 1.98222979
2 1.88426765
3 1.57798426
4 1.53849809
5 1.19409788
6 1.46246525
7 1.74632665
8 1.16421777
EOD
$d2_0 << EOD
0 1.32148653
1 1.42586974
2 1.16421777
3 1.13508535
4 1.74632665
5 1.16421777
6 1.13508535
7 1.70262802
8 1.46246525
EOD
$d2_1 << EOD
0 1.39018996
1 1.46246525
2 1.28841875
3 1.39018996
4 1.74632665
5 1.28841875
6 1.39018996
7 1.74632665
8 1.42586974
EOD
$d2_2 << EOD
0 1.42586974
1 1.53849809
2 1.46246525
3 1.57798426
4 1.70262802
5 1.46246525
6 1.57798426
7 1.70262802
8 1.53849809
EOD
$d2_3 << EOD
0 1.42586974
1 1.53849809
2 1.42586974
3 1.5
4 1.70262802
5 1.42586974
6 1.5
7 1.70262802
8 1.53849809
EOD
$d3_0 << EOD
0 1.28841875
1 1.13508535
2 1.39018996
3 1.42586974
4 1.16421777
5 1.39018996
6 1.46246525
7 1.16421777
8 1.10668192
EOD
$d3_1 << EOD
0 1.32148653
1 1.39018996
2 1.42586974
3 1.53849809
4 1.28841875
5 1.42586974
6 1.53849809
7 1.25617843
8 1.32148653
EOD
$d3_2 << EOD
0 1.28841875
1 1.39018996
2 1.28841875
3 1.46246525
4 1.32148653
5 1.28841875
6 1.46246525
7 1.35540301
8 1.25617843
EOD
$d3_3 << EOD
0 1.28841875
1 1.39018996
2 1.28841875
3 1.46246525
4 1.32148653
5 1.28841875
6 1.46246525
7 1.32148653
8 1.25617843
EOD
set terminal pngcairo size 1200,900 font "sans,10"
set output "docs/results/push/push_thresholds.png"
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
