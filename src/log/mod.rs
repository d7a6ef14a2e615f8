//! MCAP run logs: the channel records, the segment writer and the reader used by replay and
//! `info`.

pub mod records;
