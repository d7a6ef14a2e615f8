//! Benchmarks (not timed tests): `cargo bench --bench step -- [fluid|startup|squirmers|logging|checkpoint|all]`.
//!
//! - fluid: ns per grid cell per step for a fluid-only box (Taylor-Green start; z periodic, or
//!   `SQUIRM_BENCH_Z=wall` / `far-field`) at 64^3, 128^3 and 256^3 on 1 and 2 threads, beside a
//!   forward plus inverse real 3-D FFT of the same grid timed in the same sitting, and the bytes
//!   per cell the arrays count (the resident peak is measured with `/usr/bin/time -f %M`).
//! - startup: the paper's monolayer case built and stepped twice, each part timed.
//! - squirmers: the paper's monolayer size (area fraction 24%, 200 squirmers, dx = 0.2, 256^2 x
//!   `SQUIRM_BENCH_NZ` cells, default 256) split into fluid, particle and collision parts, and the
//!   cost per collocation point per step.
//! - logging: observation and MCAP writing cost at the default cadence, as a share of the step.
//! - checkpoint: write and read throughput and size per cell, 128^3 with 200 squirmers.

use std::time::{Duration, Instant};

use squirm::config::Config;
use squirm::simulation::{Simulation, StageTimes};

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
fn fft_pair_ns_per_cell(n: usize, repeats: usize) -> f64 {
    use squirm::grid::{Field, Grid, Location};
    use squirm::spectral::{SpectralSolver, Unknown};
    let grid = Grid::new([n; 3], [1.0; 3], squirm::config::Boundary::Periodic);
    let mut field = Field::zeros(grid.shape(Location::Centre));
    field.data.iter_mut().enumerate().for_each(|(index, value)| *value = (index % 7) as f64);
    let mut solver = SpectralSolver::new(&grid, Unknown::PressureIncrement);
    solver.solve(&mut field, 1.0, -1e-3);
    let clock = Instant::now();
    for _ in 0..repeats {
        solver.solve(&mut field, 1.0, -1e-3);
    }
    clock.elapsed().as_secs_f64() * 1e9 / (grid.cell_count() * repeats) as f64
}

fn fluid() {
    let boundary = std::env::var("SQUIRM_BENCH_Z").unwrap_or_else(|_| "periodic".into());
    println!("z boundary: {boundary}");
    println!("| cells | threads | ns/cell/step | FFT pair ns/cell | step / FFT pair | bytes/cell (counted) |");
    println!("|---|---|---|---|---|---|");
    for n in [64usize, 128, 256] {
        let text = format!(
            "[domain]\nlength = [6.283185307179586, 6.283185307179586, 6.283185307179586]\ncells = [{n}, {n}, {n}]\nboundary = [\"periodic\", \"periodic\", \"{boundary}\"]\n[fluid]\nre = 100.0\ninitial = \"taylor-green\"\n[time]\ndt = 0.001\n"
        );
        let config = config(&text);
        let steps = if n >= 256 { 3 } else { 10 };
        for threads in [1, 2] {
            let (elapsed, cells, memory, pair) = pool(threads).install(|| {
                let mut simulation = Simulation::new(&config).unwrap();
                time_steps(&mut simulation, 2);
                let (elapsed, _) = time_steps(&mut simulation, steps);
                let pair = fft_pair_ns_per_cell(n, steps);
                (elapsed, simulation.grid.cell_count(), simulation.memory_bytes(), pair)
            });
            let ns = elapsed.as_secs_f64() * 1e9 / (cells * steps) as f64;
            println!("| {n}^3 | {threads} | {ns:.1} | {pair:.1} | {:.1} | {} |", ns / pair, memory / cells);
        }
    }
}

fn monolayer_config() -> Config {
    let nz: usize = std::env::var("SQUIRM_BENCH_NZ").ok().and_then(|v| v.parse().ok()).unwrap_or(256);
    let text = format!(
        "[domain]\nlength = [51.2, 51.2, {}]\ncells = [256, 256, {nz}]\nboundary = [\"periodic\", \"periodic\", \"periodic\"]\n[fluid]\nre = 0.01\n[time]\ndt = 0.002\n[squirmers]\nconfine = \"monolayer\"\n[squirmers.random]\ncount = 200\nseed = 1\n[collision]\nrange = 1.0\n",
        0.2 * nz as f64
    );
    config(&text)
}

fn squirmers() {
    let config = monolayer_config();
    println!(
        "| threads | step ms | fluid ms | particles ms | collisions ms | particle+collision share | ns per collocation point |"
    );
    println!("|---|---|---|---|---|---|---|");
    for threads in [1, 2] {
        let (elapsed, stages, points) = pool(threads).install(|| {
            let mut simulation = Simulation::new(&config).unwrap();
            time_steps(&mut simulation, 1);
            let points: usize = simulation.state.bodies.iter().map(|b| b.lambda.len()).sum();
            let (elapsed, stages) = time_steps(&mut simulation, 3);
            (elapsed, stages, points)
        });
        let per = |d: Duration| d.as_secs_f64() * 1e3 / 3.0;
        let share = (stages.particles + stages.collisions).as_secs_f64() / elapsed.as_secs_f64();
        let per_point = stages.particles.as_secs_f64() * 1e9 / 3.0 / points as f64;
        println!(
            "| {threads} | {:.1} | {:.1} | {:.1} | {:.2} | {:.1}% | {per_point:.0} |",
            per(elapsed),
            per(stages.fluid),
            per(stages.particles),
            per(stages.collisions),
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
/// the first step (which touches the rest of the memory) and the second.
fn startup() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/runs/paper/monolayer_pushers_phi24.toml"))
        .expect("the paper's monolayer case");
    let config = config(&text);
    pool(2).install(|| {
        let clock = Instant::now();
        let mut simulation = Simulation::new(&config).unwrap();
        let built = clock.elapsed();
        let (first, _) = time_steps(&mut simulation, 1);
        let (second, _) = time_steps(&mut simulation, 1);
        println!("| quantity | value |");
        println!("|---|---|");
        println!("| Simulation::new | {:.2} s |", built.as_secs_f64());
        println!("| first step | {:.2} s |", first.as_secs_f64());
        println!("| start-up (both) | {:.2} s |", (built + first).as_secs_f64());
        println!("| second step | {:.2} s |", second.as_secs_f64());
    });
}

fn main() {
    let which = std::env::args().skip(1).find(|a| !a.starts_with('-')).unwrap_or_else(|| "all".into());
    if which == "fluid" || which == "all" {
        fluid();
    }
    if which == "startup" || which == "all" {
        startup();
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
}
