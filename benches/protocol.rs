//! Parsing a two-handle TX and BX frame (the examples of the protocol notes)
//! and encoding a CPX command.

use criterion::{criterion_group, criterion_main, Criterion};
use smartjoint::hw::aurora::{encode_bx, parse_bx, parse_tx, Frame, Transform};
use smartjoint::hw::cpx::{Command, Output};
use std::hint::black_box;

fn protocol(c: &mut Criterion) {
    let tx = "020A+09659+02588+00000+00000+001234-000567-012345+001230000003100000101\n0BMISSING0000003100000101\n0000";
    let frame = Frame {
        handles: vec![
            (
                0x0A,
                Transform::Valid {
                    q: [0.9659, 0.2588, 0.0, 0.0],
                    t_mm: [12.34, -5.67, -123.45],
                    rms_mm: 0.0123,
                    port_status: 0x31,
                    frame: 0x101,
                },
            ),
            (
                0x0B,
                Transform::Missing {
                    port_status: 0x31,
                    frame: 0x101,
                },
            ),
        ],
        system_status: 0,
    };
    let bx = encode_bx(&frame);
    let mut group = c.benchmark_group("protocol");
    group.bench_function("parse_tx_2_handles", |b| {
        b.iter(|| parse_tx(black_box(tx)).expect("valid"))
    });
    group.bench_function("parse_bx_2_handles", |b| {
        b.iter(|| parse_bx(black_box(&bx)).expect("valid"))
    });
    group.bench_function("encode_cpx_set_current", |b| {
        b.iter(|| {
            Command::SetCurrent {
                output: Output::One,
                amps: black_box(0.8),
            }
            .encode()
        })
    });
    group.finish();
}

criterion_group!(benches, protocol);
criterion_main!(benches);
