//! A checkpoint with any flipped byte, a truncation, a forged length, random bytes or another
//! format version is refused with an error, never read into a run, never a panic.

mod common;

use std::path::Path;

use common::{Scratch, load_case};
use squirm::checkpoint::{self, FORMAT_VERSION};
use squirm::random::SplitMix64;
use squirm::simulation::Simulation;
use squirm::simulation::serialize::write_parts;

/// The bytes of a checkpoint file as the run writes it (streamed through the digests and zstd
/// into a scratch file, then behind the header), after 3 steps.
fn real_checkpoint() -> Vec<u8> {
    let config = load_case("runs/regression/monolayer_wedge.toml", &[]);
    let mut simulation = Simulation::new(&config).unwrap();
    for _ in 0..3 {
        simulation.step().unwrap();
    }
    let directory = Scratch::new("corruption", &format!("{:?}", std::thread::current().id()));
    let state = &simulation.state;
    let path = checkpoint::write_atomic(&directory, 3, state.time, "config", |sink| write_parts(state, sink)).unwrap();
    std::fs::read(path).unwrap()
}

#[test]
fn intact_checkpoint_decodes() {
    let bytes = real_checkpoint();
    let loaded = checkpoint::decode(Path::new("intact"), &bytes).unwrap();
    assert_eq!(loaded.header.step, 3);
}

#[test]
fn every_flipped_byte_is_refused() {
    let bytes = real_checkpoint();
    let mut random = SplitMix64(1);
    // Every byte of the prefix and header, and 3000 seeded offsets in the body.
    let header_end = 16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize + 32;
    let mut offsets: Vec<usize> = (0..header_end).collect();
    offsets.extend((0..3000).map(|_| (random.next_u64() as usize) % bytes.len()));
    for offset in offsets {
        let mut damaged = bytes.clone();
        damaged[offset] ^= 1 << (random.next_u64() % 8);
        assert!(checkpoint::decode(Path::new("flipped"), &damaged).is_err(), "flip at {offset} accepted");
    }
}

#[test]
fn truncations_and_random_files_are_refused() {
    let bytes = real_checkpoint();
    for length in (0..bytes.len()).step_by(97).chain([bytes.len() - 1]) {
        assert!(checkpoint::decode(Path::new("cut"), &bytes[..length]).is_err(), "cut at {length}");
    }
    let mut generator = SplitMix64(7);
    for size in [0usize, 1, 15, 16, 17, 100, 5000] {
        let mut random: Vec<u8> = (0..size).map(|_| generator.next_u64() as u8).collect();
        assert!(checkpoint::decode(Path::new("random"), &random).is_err());
        if size >= 16 {
            random[..8].copy_from_slice(checkpoint::MAGIC);
            random[8..12].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
            assert!(checkpoint::decode(Path::new("random"), &random).is_err());
        }
    }
}

#[test]
fn other_versions_and_forged_lengths_are_refused() {
    let bytes = real_checkpoint();
    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let error = checkpoint::decode(Path::new("v2"), &other).unwrap_err().to_string();
    assert!(error.contains("version"), "{error}");

    let mut forged = bytes.clone();
    forged[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(checkpoint::decode(Path::new("forged"), &forged).is_err());

    // A header claiming a huge part: refused after reading only what the body really holds.
    let header_end = 16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&bytes[16..header_end]).unwrap();
    header["parts"][1]["length"] = serde_json::json!(u64::MAX / 4);
    let header_bytes = serde_json::to_vec(&header).unwrap();
    let mut forged = bytes[..12].to_vec();
    forged.extend_from_slice(&(header_bytes.len() as u32).to_le_bytes());
    forged.extend_from_slice(&header_bytes);
    // A forger who also rewrites the header digest still meets the part digests and lengths.
    forged.extend_from_slice(blake3::hash(&header_bytes).as_bytes());
    forged.extend_from_slice(&bytes[header_end + 32..]);
    assert!(checkpoint::decode(Path::new("huge"), &forged).is_err());
}
