//! Issue 13, memory: writing a checkpoint holds no byte copy of the state. The parts stream
//! through the digests and zstd into a scratch file a piece at a time; before, the canonical
//! bytes of the whole state (56 per cell) were built first, and they were the peak of every
//! run. Here the peak resident memory (`VmHWM`, reset through `/proc/self/clear_refs` just
//! before the write) may grow by the compressor's buffers, not by a copy of the state.
//!
//! One test in its own binary, so no other test's memory is in the same process.
//!
//! Checked against a hand mutation (reverted): `write_parts` collecting every part into a
//! buffer before handing it on (the old way): the growth was the state's size and the test failed.

use squirm::checkpoint;
use squirm::config::Config;
use squirm::simulation::Simulation;
use squirm::simulation::serialize::write_parts;

mod common;

/// A `kB` line of `/proc/self/status`, in bytes.
fn status_bytes(key: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let line =
        status.lines().find(|line| line.starts_with(key)).unwrap_or_else(|| panic!("{key} in /proc/self/status"));
    let kilobytes: u64 = line.split_whitespace().nth(1).and_then(|value| value.parse().ok()).expect("a number of kB");
    kilobytes * 1024
}

#[test]
fn writing_a_checkpoint_holds_no_copy_of_the_state() {
    let text = "[domain]\nlength = [6.283185307179586, 6.283185307179586, 6.283185307179586]\ncells = [128, 128, 128]\nboundary = [\"periodic\", \"periodic\", \"periodic\"]\n[fluid]\nre = 100.0\ninitial = \"taylor-green\"\n[time]\ndt = 0.001\n";
    let config = Config::from_toml_with_overrides(text, &[]).unwrap();
    let mut simulation = Simulation::new(&config).unwrap();
    simulation.step().unwrap();
    let directory = common::Scratch::new("checkpoint-memory", "write");
    let state = &simulation.state;

    std::fs::write("/proc/self/clear_refs", "5").expect("resetting the peak resident size (Linux >= 4.0)");
    let resident_before = status_bytes("VmRSS:");
    let path =
        checkpoint::write_atomic(&directory, state.step, state.time, "test", |sink| write_parts(state, sink)).unwrap();
    let growth = status_bytes("VmHWM:").saturating_sub(resident_before);

    let state_bytes: u64 = checkpoint::read_header(&path).unwrap().parts.iter().map(|part| part.length).sum();
    assert!(state_bytes > 100 << 20, "the state is large enough to see a copy: {state_bytes} bytes");
    assert!(
        growth < state_bytes / 8,
        "writing the checkpoint grew the resident peak by {growth} bytes; the state is {state_bytes}"
    );
}
