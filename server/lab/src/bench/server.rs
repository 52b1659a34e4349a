//! `raybeat bench server`: N WebSocket clients against a real `raybeat serve` child process
//! on loopback for a fixed time, plus one client that never reads. Prints frames per second
//! per client, p50/p99 lag (server send stamp to receipt), the server's CPU and resident
//! memory over time. Stops by itself; only 127.0.0.1 is contacted.

use anyhow::{bail, Context};
use clap::Args;
use futures_util::{SinkExt, StreamExt};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::Message;

#[derive(Args, Debug)]
pub struct BenchServerArgs {
    /// Reading clients.
    #[arg(long, default_value_t = 200)]
    pub clients: usize,
    /// Measurement time in seconds.
    #[arg(long, default_value_t = 30)]
    pub seconds: u64,
    /// Also connect one client that never reads.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub stalled: bool,
}

fn now_ms() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_secs_f64() * 1000.0
}

/// `sent_at_ms` from a frame message without parsing the whole frame (it comes early).
fn sent_at(text: &str) -> Option<f64> {
    let i = text.find("\"sent_at_ms\":")? + 13;
    let rest = &text[i..];
    let end = rest.find([',', '}'])?;
    rest[..end].trim().parse().ok()
}

fn proc_stat(pid: u32) -> Option<(f64, f64)> {
    // (cpu seconds user+system, resident MB)
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = 100.0; // USER_HZ on Linux
    let cpu = (f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / ticks;
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let rss_kb: f64 = status.lines().find(|l| l.starts_with("VmRSS:"))?.split_whitespace().nth(1)?.parse().ok()?;
    Some((cpu, rss_kb / 1024.0))
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

pub fn run(args: BenchServerArgs) -> anyhow::Result<()> {
    if args.clients == 0 || args.seconds == 0 {
        return Err(raybeat_core::Error::bad_input("--clients/--seconds", "must be at least 1").into());
    }
    let exe = std::env::current_exe()?;
    let data = tempfile::tempdir()?;
    let mut child = Command::new(exe)
        .args(["serve", "--addr", "127.0.0.1:0", "--data"])
        .arg(data.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .context("starting raybeat serve")?;
    let pid = child.id();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line)?;
    let url = line.split_whitespace().find(|w| w.starts_with("http://")).context("server did not print its URL")?;
    let ws_url = format!("{}api/ws", url.replace("http://", "ws://"));
    let base = url.to_string();

    let rt = tokio::runtime::Runtime::new()?;
    let result = rt.block_on(async move {
        // Wait for the demo song's analysis so every client gets real frames.
        let t0 = Instant::now();
        loop {
            let (mut ws, _) = tokio_tungstenite::connect_async(&ws_url).await?;
            ws.send(Message::Text(r#"{"type":"play","song":"demo","position":0}"#.into())).await?;
            let mut ready = false;
            while let Ok(Some(Ok(m))) = tokio::time::timeout(Duration::from_millis(500), ws.next()).await {
                if let Message::Text(t) = m {
                    if t.as_str().contains(r#""status":"ready""#) {
                        ready = true;
                        break;
                    }
                }
            }
            if ready {
                break;
            }
            if t0.elapsed() > Duration::from_secs(120) {
                bail!("demo song not analysed after 120 s");
            }
        }
        let _ = base;

        let stalled = if args.stalled {
            let (mut ws, _) = tokio_tungstenite::connect_async(&ws_url).await?;
            ws.send(Message::Text(r#"{"type":"play","song":"demo","position":0}"#.into())).await?;
            Some(ws) // kept open, never read
        } else {
            None
        };

        let start_at = Instant::now() + Duration::from_secs(2);
        let end_at = start_at + Duration::from_secs(args.seconds);
        let mut tasks = Vec::new();
        for i in 0..args.clients {
            let url = ws_url.clone();
            tasks.push(tokio::spawn(async move {
                let (mut ws, _) = tokio_tungstenite::connect_async(&url).await?;
                let pos = (i % 60) as f64;
                ws.send(Message::Text(format!(r#"{{"type":"play","song":"demo","position":{pos}}}"#).into())).await?;
                let mut frames = 0u64;
                let mut lags = Vec::new();
                loop {
                    let left = end_at.saturating_duration_since(Instant::now());
                    if left.is_zero() {
                        break;
                    }
                    match tokio::time::timeout(left, ws.next()).await {
                        Ok(Some(Ok(Message::Text(t)))) => {
                            if Instant::now() >= start_at {
                                if let Some(s) = sent_at(t.as_str()) {
                                    frames += 1;
                                    lags.push(now_ms() - s);
                                }
                            }
                        }
                        Ok(Some(Ok(_))) => {}
                        _ => break,
                    }
                }
                anyhow::Ok((frames, lags))
            }));
        }
        let samples = Arc::new(std::sync::Mutex::new(Vec::new()));
        let s2 = samples.clone();
        let sampler = tokio::spawn(async move {
            while Instant::now() < end_at {
                if let Some(s) = proc_stat(pid) {
                    s2.lock().unwrap().push((Instant::now(), s));
                }
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        });
        let mut per_client = Vec::new();
        let mut lags = Vec::new();
        for t in tasks {
            let (f, l) = t.await??;
            per_client.push(f as f64 / args.seconds as f64);
            lags.extend(l);
        }
        sampler.await?;
        drop(stalled);
        let samples = samples.lock().unwrap().clone();
        anyhow::Ok((per_client, lags, samples, start_at))
    });
    let _ = child.kill();
    let _ = child.wait();
    let (mut per_client, mut lags, samples, start_at) = result?;
    per_client.sort_by(f64::total_cmp);
    lags.sort_by(f64::total_cmp);
    let in_window: Vec<_> = samples.iter().filter(|(t, _)| *t >= start_at).collect();
    let (cpu_pct, rss_first, rss_max, rss_last) = match (in_window.first(), in_window.last()) {
        (Some(a), Some(b)) if b.0 > a.0 => {
            let cpu = (b.1 .0 - a.1 .0) / (b.0 - a.0).as_secs_f64() * 100.0;
            let max = in_window.iter().map(|s| s.1 .1).fold(0.0, f64::max);
            (cpu, a.1 .1, max, b.1 .1)
        }
        _ => (f64::NAN, f64::NAN, f64::NAN, f64::NAN),
    };
    println!("| clients | seconds | stalled client | fps/client min | median | lag p50 ms | lag p99 ms | server CPU % | RSS MB start | max | end |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    println!(
        "| {} | {} | {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.0} | {:.1} | {:.1} | {:.1} |",
        args.clients,
        args.seconds,
        if args.stalled { "yes" } else { "no" },
        per_client.first().copied().unwrap_or(0.0),
        percentile(&per_client, 0.5),
        percentile(&lags, 0.5),
        percentile(&lags, 0.99),
        cpu_pct,
        rss_first,
        rss_max,
        rss_last
    );
    Ok(())
}
