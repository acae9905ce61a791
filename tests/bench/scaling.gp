# Scaling of tuning cost (issue 8), from the .dat files bench_table.py writes:
#   gnuplot -e "dir='out/bench'" tests/bench/scaling.gp   ->  dir/scaling.svg
if (!exists("dir")) dir = "out/bench"
set terminal svg size 1200,380 dynamic noenhanced font "sans,12"
set output dir."/scaling.svg"
set multiplot layout 1,3
set grid
set key left top Left reverse
set title "objective evaluation vs scenarios (60 s each)"
set xlabel "scenarios"
set ylabel "wall time [ms]"
set xtics 1
set yrange [0:*]
plot dir."/scaling_scenarios.dat" using 1:2 with linespoints lw 2 title "1 thread", \
     "" using 1:3 with linespoints lw 2 title "2 threads (scenarios in parallel)"
set title "objective evaluation vs horizon (1 scenario)"
set xlabel "horizon [s]"
set xtics auto
plot dir."/scaling_horizon.dat" using 1:2 with linespoints lw 2 title "1 thread"
set title "local tuning (LN_BOBYQA, xtol 1e-3) vs tuned parameters"
set xlabel "tuned parameters"
set ylabel "evaluations to converge"
set y2label "wall time [s]"
set y2tics
set ytics nomirror
set y2range [0:*]
plot dir."/scaling_gains.dat" using 1:2 with linespoints lw 2 title "evaluations", \
     "" using 1:($3/1000) axes x1y2 with linespoints lw 2 dt 2 title "wall time [s]"
unset multiplot
