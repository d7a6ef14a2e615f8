//! Benchmarks (not timed tests): `cargo bench --bench step -- [fft|fluid|startup|response|squirmers|logging|checkpoint|scaling|all]`.
//!
//! - fft: the forward plus inverse real 3-D FFT pair at 64^3, 128^3 and 256^3, on 1 and 2
//!   threads, with rustfft's scalar kernels and with squirm's batched kernel, alternately.
//! - fluid: ns per grid cell per step for a fluid-only box (Taylor-Green start; z periodic, or
//!   `SQUIRM_BENCH_Z=wall` / `far-field`) at 64^3, 128^3 and 256^3 on 1 and 2 threads, beside a
//!   forward plus inverse real 3-D FFT of the same grid timed in the same sitting, and the bytes
//!   per cell the arrays count (the resident peak is measured with `/usr/bin/time -f %M`).
//! - startup: the paper's monolayer case built and stepped twice, each part timed.
//! - response: the implicit coupling's start-up for a large point set: the blocked Cholesky
//!   factorization (`coupling::cholesky`) against nalgebra's on one dense matrix of 3000, on 2
//!   threads, and `Simulation::new` of `runs/validation/cylinder_coupling.toml` (the paper's
//!   circular cylinder, about 2900 points: its point response assembled and factorized).
//! - squirmers: the paper's monolayer size (area fraction 24%, 200 squirmers, dx = 0.2, 256^2 x
//!   `SQUIRM_BENCH_NZ` cells, default 256) split into fluid, particle and collision parts, and the
//!   cost per collocation point per step: three steps timed after `SQUIRM_BENCH_WARM_UP` untimed
//!   ones (default 1; the implicit coupling's iteration settles over its first ten or so).
//! - logging: observation and MCAP writing cost at the default cadence, as a share of the step.
//! - checkpoint: write and read throughput and size per cell, 128^3 with 200 squirmers.
//! - scaling: on 2 threads, time per step against cells (fluid only, 64^3 to 256^3), divided
//!   by N log2 N, and against squirmers (50 to 800 in a fixed 256^2 x 64 box) per collocation
//!   point; wall and CPU time (user + system of all threads, `/proc/self/stat`), since on a
//!   shared machine the CPU time is the steadier figure.

use std::time::{Duration, Instant};

use squirm::config::Config;
use squirm::coupling::cholesky::CholeskyFactor;
use squirm::simulation::{Simulation, StageTimes};
use squirm::spectral::FftKernel;

fn config(text: &str) -> Config {
    Config::from_toml_with_overrides(text, &[]).expect("benchmark configuration")
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool")
}

fn time_steps(simulation: &mut Simulation, steps: usize) -> (Duration, StageTimes) {
    let mut total = StageTimes::default();
    let clock = Instant::now();
    for _ in 0..steps {
        let t = simulation.step_timed().expect("no blow-up");
        total.fluid += t.fluid;
        total.particles += t.particles;
        total.collisions += t.collisions;
        total.health += t.health;
    }
    (clock.elapsed(), total)
}

/// Reference for the fluid figures: one forward plus inverse real 3-D FFT of the grid (the
/// periodic Poisson solve of `spectral::SpectralSolver`: transforms, a diagonal division, no
/// more), timed in the same sitting, so a loaded machine shows in both.
fn fft_pair_ns_per_cell(n: usize, repeats: usize, kernel: FftKernel) -> f64 {
    use squirm::grid::{Field, Grid, Location};
    use squirm::spectral::{SpectralSolver, Unknown};
    let grid = Grid::new([n; 3], [1.0; 3], squirm::config::Boundary::Periodic);
    let mut field = Field::zeros(grid.shape(Location::Centre));
    field.data.iter_mut().enumerate().for_each(|(index, value)| *value = (index % 7) as f64);
    let mut solver = SpectralSolver::with_fft_kernel(&grid, Unknown::PressureIncrement, kernel);
    solver.solve(&mut field, 1.0, -1e-3);
    let clock = Instant::now();
    for _ in 0..repeats {
        solver.solve(&mut field, 1.0, -1e-3);
    }
    clock.elapsed().as_secs_f64() * 1e9 / (grid.cell_count() * repeats) as f64
}

/// CPU time of this process so far (user + system, all threads), from `/proc/self/stat`
/// (Linux; 100 ticks a second); None elsewhere.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name's closing parenthesis: state, ppid, ... utime is the 12th,
    // stime the 13th.
    let fields: Vec<&str> = stat[stat.rfind(')')? + 1..].split_whitespace().collect();
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 / 100.0)
}

/// A fluid-only cube of n^3 cells, Taylor-Green start, z boundary `boundary`.
fn taylor_green_box(n: usize, boundary: &str) -> Config {
    config(&format!(
        "[domain]\nlength = [6.283185307179586, 6.283185307179586, 6.283185307179586]\ncells = [{n}, {n}, {n}]\nboundary = [\"periodic\", \"periodic\", \"{boundary}\"]\n[fluid]\nre = 100.0\ninitial = \"taylor-green\"\n[time]\ndt = 0.001\n"
    ))
}

/// The FFT kernels old (rustfft's scalar kernels) and new (`spectral::batched_fft`) on the same
/// forward plus inverse real 3-D FFT pair, alternately, five rounds each: the best round of each
/// and the ratio of the medians, which a shared machine disturbs less than either figure alone.
fn fft() {
    println!(
        "| cells | threads | rustfft scalar ns/cell (best, median) | batched ns/cell (best, median) | median ratio |"
    );
    println!("|---|---|---|---|---|");
    for n in [64usize, 128, 256] {
        let repeats = match n {
            64 => 40,
            128 => 10,
            _ => 3,
        };
        for threads in [1, 2] {
            let (mut old, mut new): (Vec<f64>, Vec<f64>) = pool(threads).install(|| {
                (0..5)
                    .map(|_| {
                        let old = fft_pair_ns_per_cell(n, repeats, FftKernel::RustfftScalar);
                        (old, fft_pair_ns_per_cell(n, repeats, FftKernel::Batched))
                    })
                    .unzip()
            });
            old.sort_by(f64::total_cmp);
            new.sort_by(f64::total_cmp);
            println!(
                "| {n}^3 | {threads} | {:.1}, {:.1} | {:.1}, {:.1} | {:.2} |",
                old[0],
                old[2],
                new[0],
                new[2],
                old[2] / new[2]
            );
        }
    }
}

/// The fluid step against the FFT pair of its grid (timed after it in the same round), 64^3 to
/// 256^3 on 1 and 2 threads. SQUIRM_BENCH_ROUNDS=N (default 1) runs every row N times, all rows
/// once per round, and gives each row's best round and median: on a host whose speed wanders
/// between minutes, the best round is what the code does, and the ratio to the pair of the same
/// round shows how far the host was from its own best.
fn fluid() {
    let boundary = std::env::var("SQUIRM_BENCH_Z").unwrap_or_else(|_| "periodic".into());
    let rounds: usize = std::env::var("SQUIRM_BENCH_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(1).max(1);
    let rows: Vec<(usize, usize)> = [64usize, 128, 256].iter().flat_map(|&n| [(n, 1), (n, 2)]).collect();
    let mut samples: Vec<Vec<(f64, f64)>> = vec![Vec::new(); rows.len()];
    let mut memory_per_cell = vec![0; rows.len()];
    for _ in 0..rounds {
        for (row, &(n, threads)) in rows.iter().enumerate() {
            let config = taylor_green_box(n, &boundary);
            let steps = if n >= 256 { 3 } else { 10 };
            let (elapsed, cells, memory, pair) = pool(threads).install(|| {
                let mut simulation = Simulation::new(&config).unwrap();
                time_steps(&mut simulation, 2);
                let (elapsed, _) = time_steps(&mut simulation, steps);
                let pair = fft_pair_ns_per_cell(n, steps, FftKernel::default());
                (elapsed, simulation.grid.cell_count(), simulation.memory_bytes(), pair)
            });
            samples[row].push((elapsed.as_secs_f64() * 1e9 / (cells * steps) as f64, pair));
            memory_per_cell[row] = memory / cells;
        }
    }
    println!("z boundary: {boundary}, {rounds} round(s): best and median of each row");
    println!(
        "| cells | threads | ns/cell/step (best, median) | FFT pair ns/cell (best, median) | step / FFT pair (median) | bytes/cell (counted) |"
    );
    println!("|---|---|---|---|---|---|");
    let best_and_median = |mut values: Vec<f64>| {
        values.sort_by(f64::total_cmp);
        (values[0], values[values.len() / 2])
    };
    for ((&(n, threads), samples), memory) in rows.iter().zip(samples).zip(memory_per_cell) {
        let (step, pair) = best_and_median(samples.iter().map(|s| s.0).collect());
        let (pair_best, pair_median) = best_and_median(samples.iter().map(|s| s.1).collect());
        let (_, ratio) = best_and_median(samples.iter().map(|s| s.0 / s.1).collect());
        println!(
            "| {n}^3 | {threads} | {step:.1}, {pair:.1} | {pair_best:.1}, {pair_median:.1} | {ratio:.1} | {memory} |"
        );
    }
}

fn monolayer_config() -> Config {
    let nz: usize = std::env::var("SQUIRM_BENCH_NZ").ok().and_then(|v| v.parse().ok()).unwrap_or(256);
    let text = format!(
        "[domain]\nlength = [51.2, 51.2, {}]\ncells = [256, 256, {nz}]\nboundary = [\"periodic\", \"periodic\", \"periodic\"]\n[fluid]\nre = 0.01\n[time]\ndt = 0.002\n[squirmers]\nconfine = \"monolayer\"\n[squirmers.random]\ncount = 200\nseed = 1\n[collision]\nrange = 1.0\n",
        0.2 * nz as f64
    );
    config(&format!("{text}{}", coupling_table()))
}

/// The coupling of the benches with bodies: the paper's explicit scheme, so that their figures
/// compare with docs/performance.md's history; SQUIRM_BENCH_COUPLING=implicit: the runs'
/// default, the implicit coupling (issue 9).
fn coupling_table() -> String {
    let coupling = std::env::var("SQUIRM_BENCH_COUPLING").unwrap_or_else(|_| "explicit".into());
    format!("[forcing]\ncoupling = \"{coupling}\"\n")
}

fn squirmers() {
    let config = monolayer_config();
    let warm_up: usize = std::env::var("SQUIRM_BENCH_WARM_UP").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    println!(
        "| threads | step ms | fluid ms | particles ms | collisions ms | health check ms | particle+collision share | ns per collocation point |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for threads in [1, 2] {
        let (elapsed, stages, points) = pool(threads).install(|| {
            let mut simulation = Simulation::new(&config).unwrap();
            time_steps(&mut simulation, warm_up);
            let points: usize = simulation.state.bodies.iter().map(|b| b.lambda.len()).sum();
            let (elapsed, stages) = time_steps(&mut simulation, 3);
            eprintln!(
                "coupling iterations in the last step: {} (after {warm_up} untimed)",
                simulation.coupling.iterations
            );
            (elapsed, stages, points)
        });
        let per = |d: Duration| d.as_secs_f64() * 1e3 / 3.0;
        let share = (stages.particles + stages.collisions).as_secs_f64() / elapsed.as_secs_f64();
        let per_point = stages.particles.as_secs_f64() * 1e9 / 3.0 / points as f64;
        println!(
            "| {threads} | {:.1} | {:.1} | {:.1} | {:.2} | {:.1} | {:.1}% | {per_point:.0} |",
            per(elapsed),
            per(stages.fluid),
            per(stages.particles),
            per(stages.collisions),
            per(stages.health),
            100.0 * share
        );
    }
}

/// Checkpoint write and read throughput for 128^3 cells with 200 squirmers in a monolayer.
fn checkpoints() {
    use squirm::checkpoint;
    use squirm::checkpoint::state_hash_of;
    use squirm::simulation::serialize::write_parts;
    let text = "[domain]\nlength = [51.2, 51.2, 51.2]\ncells = [128, 128, 128]\nboundary = [\"periodic\", \"periodic\", \"periodic\"]\n[fluid]\nre = 0.01\ninitial = \"taylor-green\"\n[time]\ndt = 0.002\n[squirmers]\nconfine = \"monolayer\"\n[squirmers.random]\ncount = 200\nseed = 1\n";
    let mut simulation = Simulation::new(&config(text)).unwrap();
    simulation.step().unwrap();
    let directory = std::env::temp_dir().join(format!("squirm-bench-checkpoint-{}", std::process::id()));
    let state = &simulation.state;
    let clock = Instant::now();
    state_hash_of(state);
    let hashed = clock.elapsed();
    let clock = Instant::now();
    let path =
        checkpoint::write_atomic(&directory, state.step, state.time, "bench", |sink| write_parts(state, sink)).unwrap();
    let written = clock.elapsed();
    let clock = Instant::now();
    let loaded = checkpoint::read(&path).unwrap();
    let read = clock.elapsed();
    let file_bytes = std::fs::metadata(&path).unwrap().len();
    let _ = std::fs::remove_dir_all(&directory);
    let raw: u64 = loaded.header.parts.iter().map(|part| part.length).sum();
    let cells = simulation.grid.cell_count() as f64;
    let rate = |d: Duration| raw as f64 / 1e6 / d.as_secs_f64();
    println!("| quantity | value |");
    println!("|---|---|");
    println!("| state bytes | {raw} ({:.1} per cell) |", raw as f64 / cells);
    println!("| file bytes | {file_bytes} ({:.1} per cell) |", file_bytes as f64 / cells);
    println!("| blake3 state hash (streamed) | {:.0} MB/s |", rate(hashed));
    println!(
        "| write (streamed: digests, zstd level 3, scratch file, copy, fsync, rename) | {:.0} MB/s |",
        rate(written)
    );
    println!("| read and verify | {:.0} MB/s |", rate(read));
}

/// Wall and CPU time of `steps` steps after `warm_up` untimed ones, with the stage times.
fn timed_with_cpu(simulation: &mut Simulation, warm_up: usize, steps: usize) -> (Duration, Option<f64>, StageTimes) {
    time_steps(simulation, warm_up);
    let cpu_before = cpu_seconds();
    let (elapsed, stages) = time_steps(simulation, steps);
    let cpu = cpu_before.zip(cpu_seconds()).map(|(before, after)| after - before);
    (elapsed, cpu, stages)
}

fn or_na(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "n/a".to_string(), |v| format!("{v:.decimals$}"))
}

/// The issue 13 scaling table on 2 threads: the fluid step against cells (N log N: the FFTs),
/// and the particle part against collocation points (linear: spreading and gathering over the
/// delta kernel's 4^3 cells around each point).
fn scaling() {
    let reference_cells = (128usize * 128 * 128) as f64;
    let n_log_n = |cells: f64| cells * cells.log2();
    println!("Fluid only, periodic cube, Taylor-Green start, 2 threads; 'per N log2 N' is relative to 128^3");
    println!(
        "| cells | steps | wall ms/step | wall ns/cell | wall per N log2 N | CPU ms/step | CPU ns/cell | CPU per N log2 N |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let rows: Vec<(usize, usize, f64, Option<f64>)> = [64usize, 96, 128, 192, 256]
        .into_iter()
        .map(|n| {
            let config = taylor_green_box(n, "periodic");
            // About ten 128^3 steps' worth of cells per size, at least 3 steps.
            let steps = ((10.0 * reference_cells / (n * n * n) as f64).round() as usize).clamp(3, 80);
            let (elapsed, cpu, _) = pool(2).install(|| {
                let mut simulation = Simulation::new(&config).unwrap();
                timed_with_cpu(&mut simulation, 2, steps)
            });
            (n, steps, elapsed.as_secs_f64() / steps as f64, cpu.map(|seconds| seconds / steps as f64))
        })
        .collect();
    let (_, _, wall_128, cpu_128) = rows.iter().find(|row| row.0 == 128).copied().expect("a 128^3 row");
    let (wall_reference, cpu_reference) =
        (wall_128 / n_log_n(reference_cells), cpu_128.map(|seconds| seconds / n_log_n(reference_cells)));
    for (n, steps, wall, cpu) in rows {
        let cells = (n * n * n) as f64;
        println!(
            "| {n}^3 | {steps} | {:.1} | {:.1} | {:.2} | {} | {} | {} |",
            wall * 1e3,
            wall * 1e9 / cells,
            wall / n_log_n(cells) / wall_reference,
            or_na(cpu.map(|c| c * 1e3), 1),
            or_na(cpu.map(|c| c * 1e9 / cells), 1),
            or_na(cpu.zip(cpu_reference).map(|(c, r)| c / n_log_n(cells) / r), 2),
        );
    }
    println!();
    println!(
        "Squirmers placed at random in a periodic 51.2 x 51.2 x 12.8 box (256^2 x 64 cells, a/dx = 5), 2 threads; \
         the per-point columns are the cost added since the row above (the first: the box without squirmers), per added collocation point"
    );
    println!(
        "| squirmers | collocation points | step ms | fluid ms | particles ms | collisions ms | particles ns per added point | step CPU ms | step CPU ns per added point |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let box_text = "[domain]\nlength = [51.2, 51.2, 12.8]\ncells = [256, 256, 64]\nboundary = [\"periodic\", \"periodic\", \"periodic\"]\n[fluid]\nre = 0.01\n[time]\ndt = 0.002\n[collision]\nrange = 1.0\n";
    // The particle stage costs something without squirmers too (clearing the forcing field,
    // 24 bytes a cell), and so does having bodies at all: the per-point columns are the
    // marginal cost, what the added points cost over the row above. Linear cost: a constant.
    let mut previous: Option<(usize, f64, Option<f64>)> = None;
    let mut with_squirmers: Vec<(f64, f64, Option<f64>)> = Vec::new();
    for count in [0usize, 50, 100, 200, 400, 800] {
        let placement =
            if count == 0 { String::new() } else { format!("[squirmers.random]\ncount = {count}\nseed = 1\n") };
        let config = config(&format!("{box_text}{placement}{}", coupling_table()));
        let steps = 5;
        let (elapsed, cpu, stages, points) = pool(2).install(|| {
            let mut simulation = Simulation::new(&config).unwrap();
            let points: usize = simulation.state.bodies.iter().map(|b| b.lambda.len()).sum();
            let (elapsed, cpu, stages) = timed_with_cpu(&mut simulation, 1, steps);
            (elapsed, cpu, stages, points)
        });
        let per_step_ms = |d: Duration| d.as_secs_f64() * 1e3 / steps as f64;
        let cpu = cpu.map(|seconds| seconds / steps as f64);
        let particles = stages.particles.as_secs_f64() / steps as f64;
        let (points_before, particles_before, cpu_before) = previous.unwrap_or((points, particles, cpu));
        previous = Some((points, particles, cpu));
        if points > 0 {
            with_squirmers.push((points as f64, particles, cpu));
        }
        let per_added_point = |seconds: f64| {
            if points == points_before {
                "-".to_string()
            } else {
                format!("{:.0}", seconds * 1e9 / (points - points_before) as f64)
            }
        };
        println!(
            "| {count} | {points} | {:.1} | {:.1} | {:.1} | {:.2} | {} | {} | {} |",
            per_step_ms(elapsed),
            per_step_ms(stages.fluid),
            per_step_ms(stages.particles),
            per_step_ms(stages.collisions),
            per_added_point(particles - particles_before),
            or_na(cpu.map(|c| c * 1e3), 1),
            cpu.zip(cpu_before).map_or_else(|| "n/a".to_string(), |(c, before)| per_added_point(c - before)),
        );
    }
    let fit = |samples: &[(f64, f64)]| {
        let (slope, intercept) = least_squares(samples);
        let worst = samples.iter().map(|(x, y)| ((y - intercept - slope * x) / y).abs()).fold(0.0, f64::max);
        format!("{:.1} ms + {:.0} ns x points (residuals at most {:.1}%)", intercept * 1e3, slope * 1e9, 100.0 * worst)
    };
    let particles: Vec<(f64, f64)> = with_squirmers.iter().map(|(x, particles, _)| (*x, *particles)).collect();
    println!("Least-squares line over the rows with squirmers: particles {}", fit(&particles));
    let cpu: Option<Vec<(f64, f64)>> = with_squirmers.iter().map(|(x, _, cpu)| cpu.map(|c| (*x, c))).collect();
    println!(
        "Least-squares line over the rows with squirmers: step CPU {}",
        cpu.map_or_else(|| "n/a".into(), |c| fit(&c))
    );
}

/// Slope and intercept of the least-squares line through `samples` (x, y).
fn least_squares(samples: &[(f64, f64)]) -> (f64, f64) {
    let count = samples.len() as f64;
    let mean_x = samples.iter().map(|(x, _)| x).sum::<f64>() / count;
    let mean_y = samples.iter().map(|(_, y)| y).sum::<f64>() / count;
    let covariance: f64 = samples.iter().map(|(x, y)| (x - mean_x) * (y - mean_y)).sum();
    let variance: f64 = samples.iter().map(|(x, _)| (x - mean_x).powi(2)).sum();
    let slope = covariance / variance;
    (slope, mean_y - slope * mean_x)
}

/// Logging overhead at the default cadence (records every 10 steps, field planes every 100)
/// for the 200-squirmer monolayer, on 2 threads.
fn logging() {
    use squirm::log::{ChannelLayout, ChannelSequences, LogMetadata, SegmentWriter};
    use squirm::simulation::outputs::OutputSchedule;
    let config = monolayer_config();
    let directory = std::env::temp_dir().join(format!("squirm-bench-log-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    pool(2).install(|| {
        let mut simulation = Simulation::new(&config).unwrap();
        time_steps(&mut simulation, 1);
        let (elapsed, _) = time_steps(&mut simulation, 3);
        let step = elapsed.as_secs_f64() / 3.0;
        let layout = ChannelLayout {
            plane_names: config.output.planes.iter().map(|p| p.name.clone()).collect(),
            foxglove: false,
            squirmer_radius: 1.0,
            obstacle_shapes: Vec::new(),
        };
        let mut writer = SegmentWriter::create(
            &directory.join("segment-0000.mcap"),
            &LogMetadata::default(),
            &layout,
            &ChannelSequences::new(),
        )
        .unwrap();
        let schedule = OutputSchedule::new(&config);
        let repeats = 20;
        let clock = Instant::now();
        for _ in 0..repeats {
            schedule.write_records(&simulation, &mut writer).unwrap();
        }
        let records = clock.elapsed().as_secs_f64() / repeats as f64;
        let clock = Instant::now();
        for _ in 0..3 {
            schedule.write_fields(&simulation, &mut writer).unwrap();
        }
        let fields = clock.elapsed().as_secs_f64() / 3.0;
        writer.finish().unwrap();
        let bytes = std::fs::metadata(directory.join("segment-0000.mcap")).map(|m| m.len()).unwrap_or(0);
        let per_step = records / schedule.log_every as f64 + fields / schedule.field_every as f64;
        println!("| quantity | value |");
        println!("|---|---|");
        println!("| step (2 threads) | {:.1} ms |", step * 1e3);
        println!("| diagnostics + particles records, per logged step | {:.2} ms |", records * 1e3);
        println!("| field planes, per field step | {:.1} ms |", fields * 1e3);
        println!("| overhead at log_every = 10, field_every = 100 | {:.2}% of the step |", 100.0 * per_step / step);
        println!("| segment bytes written ({repeats} record steps, 3 field steps) | {bytes} |");
    });
    let _ = std::fs::remove_dir_all(&directory);
}

/// Start-up of the paper's monolayer case (`runs/paper/monolayer_pushers_phi24.toml`) on 2
/// threads: building the simulation (placement, bodies, plans, the spectra's first touch), then
/// the first step (which touches the rest of the memory) and the second. Measured in the
/// explicit coupling, whose steps do not iterate, so that the first step's excess over the
/// second is the first touch; the implicit coupling the file asks for adds the measurement of
/// the point response to `Simulation::new`, printed last.
fn startup() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/runs/paper/monolayer_pushers_phi24.toml"))
        .expect("the paper's monolayer case");
    let explicit = text.replace("coupling = \"implicit\"", "coupling = \"explicit\"");
    assert_ne!(explicit, text, "the paper's monolayer case no longer names the implicit coupling");
    let explicit_config = config(&explicit);
    pool(2).install(|| {
        let clock = Instant::now();
        let mut simulation = Simulation::new(&explicit_config).unwrap();
        let built = clock.elapsed();
        let (first, _) = time_steps(&mut simulation, 1);
        let (second, _) = time_steps(&mut simulation, 1);
        println!("| quantity | value |");
        println!("|---|---|");
        println!("| Simulation::new | {:.2} s |", built.as_secs_f64());
        println!("| first step | {:.2} s |", first.as_secs_f64());
        println!("| start-up (both) | {:.2} s |", (built + first).as_secs_f64());
        println!("| second step | {:.2} s |", second.as_secs_f64());
        let clock = Instant::now();
        let implicit = Simulation::new(&config(&text)).unwrap();
        println!(
            "| Simulation::new, implicit coupling (point response measured) | {:.2} s |",
            clock.elapsed().as_secs_f64()
        );
        drop(implicit);
    });
}

/// The implicit coupling's start-up for large point sets (module doc, "response").
fn response() {
    let n = 3000;
    let mut random = squirm::random::SplitMix64(5);
    let m = nalgebra::DMatrix::from_fn(n, n, |_, _| 2.0 * random.uniform() - 1.0);
    let matrix = &m * m.transpose() / n as f64 + nalgebra::DMatrix::identity(n, n);
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/runs/validation/cylinder_coupling.toml"))
        .expect("the cylinder coupling case");
    let cylinder = config(&text);
    pool(2).install(|| {
        let clock = Instant::now();
        let blocked = CholeskyFactor::new(matrix.clone()).expect("positive definite");
        let ours = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let unblocked = nalgebra::Cholesky::new(matrix.clone()).expect("positive definite");
        let theirs = clock.elapsed().as_secs_f64();
        let b = nalgebra::DVector::from_element(n, 1.0);
        let reference = unblocked.solve(&b);
        let difference = (blocked.solve(&b) - &reference).norm() / reference.norm();
        let clock = Instant::now();
        let simulation = Simulation::new(&cylinder).unwrap();
        let built = clock.elapsed().as_secs_f64();
        drop(simulation);
        let multiply_adds = (n as f64).powi(3) / 3.0;
        println!("| quantity | value |");
        println!("|---|---|");
        println!(
            "| Cholesky of {n} x {n}, blocked (coupling::cholesky) | {ours:.2} s ({:.1} G multiply-adds/s) |",
            multiply_adds / ours / 1e9
        );
        println!(
            "| the same, nalgebra (unblocked) | {theirs:.2} s ({:.1} G multiply-adds/s) |",
            multiply_adds / theirs / 1e9
        );
        println!("| relative difference of the two solutions | {difference:.1e} |");
        println!("| Simulation::new, runs/validation/cylinder_coupling.toml | {built:.1} s |");
    });
}

fn main() {
    let which = std::env::args().skip(1).find(|a| !a.starts_with('-')).unwrap_or_else(|| "all".into());
    if which == "fft" || which == "all" {
        fft();
    }
    if which == "fluid" || which == "all" {
        fluid();
    }
    if which == "startup" || which == "all" {
        startup();
    }
    if which == "response" || which == "all" {
        response();
    }
    if which == "squirmers" || which == "all" {
        squirmers();
    }
    if which == "logging" || which == "all" {
        logging();
    }
    if which == "checkpoint" || which == "all" {
        checkpoints();
    }
    if which == "scaling" || which == "all" {
        scaling();
    }
}
