//! `tisphi run --view`: a window (minifb, X11) that shows the particles as the run advances,
//! drawn as `tisphi render` draws them. Keys: Space pauses and resumes, N (or Right) steps once
//! while paused, F changes the colour field, S saves a screenshot into the output folder, Q or
//! Escape closes the view (the run goes on). The window lives on its own thread; the run hands
//! it a frame every refresh interval and, unless the view is paused, goes on at once. The
//! interval is the asked one, or longer where drawing a frame takes more than a twentieth of it,
//! so that the view never takes more than 5% of a core from the run (a large run refreshes less
//! often).

use crate::render::{self, Picture, Style, View};
use minifb::{Key, KeyRepeat, Window, WindowOptions};
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use tisphi::output::vtk::Frame;
use tisphi::runner::ViewReply;

/// The fields F cycles through.
const FIELDS: [&str; 6] = ["eps_eq", "speed", "p", "syy", "rho", "eps_p"];

/// What the run hands the window.
enum Message {
    /// The particles after a step.
    Frame(Frame),
    /// The run has ended.
    End,
}

/// The run's side of the view.
pub struct Viewer {
    frames: Mutex<Sender<Message>>,
    replies: Mutex<Receiver<ViewReply>>,
    closed: std::sync::Arc<AtomicBool>,
    stop: std::sync::Arc<AtomicBool>,
    /// The refresh interval, microseconds (the window thread lengthens it).
    interval: std::sync::Arc<AtomicU64>,
    thread: Mutex<Option<std::thread::JoinHandle<()>>>,
}

/// What the window needs to know of the run.
pub struct Setup {
    /// The output folder (screenshots go there).
    pub out: PathBuf,
    /// The run's name, in the title.
    pub name: String,
    /// Particle spacing, m.
    pub spacing: f64,
    /// The field shown first.
    pub field: String,
    /// Refreshes per second.
    pub fps: f64,
    /// Also save the last picture shown here when the run ends.
    pub last_picture: Option<PathBuf>,
    /// The x-y box of the domain, m (the picture covers it and the first frame).
    pub domain: ([f64; 2], [f64; 2]),
    /// The run's Ctrl-C flag: a paused view lets the run go when it is raised.
    pub stop: std::sync::Arc<AtomicBool>,
}

impl Viewer {
    /// Starts the window thread.
    pub fn start(setup: Setup) -> Viewer {
        let (frame_tx, frame_rx) = channel::<Message>();
        let (reply_tx, reply_rx) = channel::<ViewReply>();
        let closed = std::sync::Arc::new(AtomicBool::new(false));
        let stop = setup.stop.clone();
        let flag = closed.clone();
        let asked = 1e6 / setup.fps.clamp(0.1, 120.0);
        let interval = std::sync::Arc::new(AtomicU64::new(asked as u64));
        let shared = interval.clone();
        let thread =
            std::thread::spawn(move || window_loop(setup, frame_rx, reply_tx, flag, shared, asked));
        Viewer {
            frames: Mutex::new(frame_tx),
            replies: Mutex::new(reply_rx),
            closed,
            stop,
            interval,
            thread: Mutex::new(Some(thread)),
        }
    }

    /// Refresh interval, s, until the window is closed.
    pub fn interval(&self) -> Option<f64> {
        (!self.closed.load(Ordering::Relaxed))
            .then(|| self.interval.load(Ordering::Relaxed) as f64 * 1e-6)
    }

    /// Hands a frame to the window and waits for its reply (at once unless paused).
    pub fn show(&self, frame: Frame) -> ViewReply {
        if self.closed.load(Ordering::Relaxed) {
            return ViewReply::Go;
        }
        let sent = self
            .frames
            .lock()
            .map(|tx| tx.send(Message::Frame(frame)).is_ok())
            .unwrap_or(false);
        if !sent {
            return ViewReply::Go;
        }
        let Ok(rx) = self.replies.lock() else {
            return ViewReply::Go;
        };
        loop {
            match rx.recv_timeout(std::time::Duration::from_millis(100)) {
                Ok(reply) => return reply,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout)
                    if !self.stop.load(Ordering::Relaxed) => {}
                Err(_) => return ViewReply::Go,
            }
        }
    }

    /// Tells the window the run has ended and waits for it (it saves the last picture if
    /// asked, and closes).
    pub fn finish(&self) {
        self.closed.store(true, Ordering::Relaxed);
        if let Ok(tx) = self.frames.lock() {
            drop(tx.send(Message::End));
        }
        if let Some(t) = self.thread.lock().ok().and_then(|mut t| t.take()) {
            drop(t.join());
        }
    }
}

/// RGB bytes as minifb's 0RGB words.
fn words(p: &Picture) -> Vec<u32> {
    p.rgb
        .chunks(3)
        .map(|c| (u32::from(c[0]) << 16) | (u32::from(c[1]) << 8) | u32::from(c[2]))
        .collect()
}

fn window_loop(
    setup: Setup,
    frames: Receiver<Message>,
    replies: Sender<ViewReply>,
    closed: std::sync::Arc<AtomicBool>,
    interval: std::sync::Arc<AtomicU64>,
    asked: f64,
) {
    let mut field = setup.field.clone();
    let mut window: Option<Window> = None;
    let mut current: Option<Frame> = None;
    let mut picture: Option<Picture> = None;
    let mut bounds: Option<([f64; 2], [f64; 2])> = None;
    let mut paused = false;
    let mut waiting = false;
    let mut redraw = false;
    loop {
        match frames.recv_timeout(std::time::Duration::from_millis(100)) {
            Ok(Message::End) => break,
            Ok(Message::Frame(f)) => {
                if paused {
                    waiting = true;
                } else {
                    let _ = replies.send(ViewReply::Go);
                }
                bounds.get_or_insert_with(|| render::union(render::bounds(&f), setup.domain));
                current = Some(f);
                redraw = true;
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(_) => break,
        }
        if let (true, Some(frame), Some(b)) = (redraw, &current, bounds) {
            let started = std::time::Instant::now();
            let style = Style {
                log: matches!(field.as_str(), "eps_eq" | "eps_p"),
                field: field.clone(),
                width: 1000,
                view: View::Slice,
                range: None,
            };
            let drawn = render::frame_range(frame, &style).and_then(|range| {
                render::draw(frame, setup.spacing, b, range, &style, &setup.name)
            });
            match drawn {
                Ok(p) => picture = Some(p),
                Err(e) => {
                    eprintln!("note: the view closes: {e}; the run goes on");
                    closed.store(true, Ordering::Relaxed);
                    break;
                }
            }
            redraw = false;
            if window.is_none()
                && let Some(p) = &picture
                && !closed.load(Ordering::Relaxed)
            {
                let title = format!(
                    "tisphi: {} (Space pause, N step, F field, S screenshot, Q close)",
                    setup.name
                );
                match Window::new(
                    &title,
                    p.width as usize,
                    p.height as usize,
                    WindowOptions::default(),
                ) {
                    Ok(w) => window = Some(w),
                    Err(e) => {
                        eprintln!(
                            "note: --view cannot open a window ({e}); the run goes on without it"
                        );
                        closed.store(true, Ordering::Relaxed);
                    }
                }
            }
            if let (Some(w), Some(p)) = (window.as_mut(), &picture) {
                let _ = w.update_with_buffer(&words(p), p.width as usize, p.height as usize);
            }
            let busy = started.elapsed().as_secs_f64() * 1e6;
            interval.store(asked.max(20.0 * busy) as u64, Ordering::Relaxed);
        } else if let Some(w) = window.as_mut() {
            w.update();
        }
        let Some(w) = window.as_mut() else {
            if closed.load(Ordering::Relaxed) && waiting {
                let _ = replies.send(ViewReply::Go);
                waiting = false;
            }
            continue;
        };
        if !w.is_open() || w.is_key_down(Key::Escape) || w.is_key_down(Key::Q) {
            closed.store(true, Ordering::Relaxed);
            window = None;
            if waiting {
                let _ = replies.send(ViewReply::Go);
                waiting = false;
            }
            continue;
        }
        for key in w.get_keys_pressed(KeyRepeat::No) {
            match key {
                Key::Space => {
                    paused = !paused;
                    if !paused && waiting {
                        let _ = replies.send(ViewReply::Go);
                        waiting = false;
                    }
                }
                Key::N | Key::Right if paused && waiting => {
                    let _ = replies.send(ViewReply::Step);
                    waiting = false;
                }
                Key::F => {
                    // The next of FIELDS that the frames hold.
                    let at = FIELDS
                        .iter()
                        .position(|f| *f == field)
                        .unwrap_or(FIELDS.len() - 1);
                    let next = (1..=FIELDS.len())
                        .map(|k| FIELDS[(at + k) % FIELDS.len()])
                        .find(|f| {
                            current
                                .as_ref()
                                .is_some_and(|c| render::field_values(c, f).is_ok())
                        });
                    if let Some(f) = next {
                        field = f.to_string();
                        redraw = true;
                    }
                }
                Key::S => {
                    if let (Some(p), Some(f)) = (&picture, &current) {
                        let path = setup.out.join(format!("view_t{:.4}_{field}.png", f.time));
                        match render::write_png(&path, p) {
                            Ok(()) => eprintln!("view: saved {}", path.display()),
                            Err(e) => eprintln!("view: {e}"),
                        }
                    }
                }
                _ => {}
            }
        }
    }
    if let (Some(path), Some(p)) = (&setup.last_picture, &picture)
        && let Err(e) = render::write_png(path, p)
    {
        eprintln!("view: {e}");
    }
}
