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
use std::ops::ControlFlow;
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

/// The window thread: shows each frame the run hands it, answers the run (at once, or when the
/// view is resumed or stepped while paused) and follows the keys, until the run ends; then saves
/// the last picture if asked.
fn window_loop(
    setup: Setup,
    frames: Receiver<Message>,
    replies: Sender<ViewReply>,
    closed: std::sync::Arc<AtomicBool>,
    interval: std::sync::Arc<AtomicU64>,
    asked: f64,
) {
    let mut view = WindowState {
        field: setup.field.clone(),
        setup,
        replies,
        closed,
        interval,
        asked,
        window: None,
        current: None,
        picture: None,
        bounds: None,
        paused: false,
        waiting: false,
        redraw: false,
    };
    loop {
        match frames.recv_timeout(std::time::Duration::from_millis(100)) {
            Ok(Message::End) => break,
            Ok(Message::Frame(f)) => view.receive(f),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(_) => break,
        }
        if view.refresh().is_break() {
            break;
        }
        view.follow_window();
    }
    view.save_last_picture();
}

/// What the window thread holds between frames.
struct WindowState {
    /// What the window knows of the run.
    setup: Setup,
    /// The replies to the run.
    replies: Sender<ViewReply>,
    /// Raised when the view is closed (the run then stops handing it frames).
    closed: std::sync::Arc<AtomicBool>,
    /// The refresh interval, microseconds, shared with the run.
    interval: std::sync::Arc<AtomicU64>,
    /// The asked refresh interval, microseconds.
    asked: f64,
    /// The field shown.
    field: String,
    /// The window, once the first picture is drawn (none after it is closed).
    window: Option<Window>,
    /// The last frame received.
    current: Option<Frame>,
    /// The last picture drawn.
    picture: Option<Picture>,
    /// The x-y box the pictures cover, m: the domain and the first frame.
    bounds: Option<([f64; 2], [f64; 2])>,
    /// Paused: the run waits for Space or N after each frame.
    paused: bool,
    /// The run waits for a reply to the current frame.
    waiting: bool,
    /// The picture is out of date.
    redraw: bool,
}

impl WindowState {
    /// Takes a frame of the run; the run goes on at once unless the view is paused.
    fn receive(&mut self, frame: Frame) {
        if self.paused {
            self.waiting = true;
        } else {
            let _ = self.replies.send(ViewReply::Go);
        }
        self.bounds
            .get_or_insert_with(|| render::union(render::bounds(&frame), self.setup.domain));
        self.current = Some(frame);
        self.redraw = true;
    }

    /// Lets a run that waits for a reply go on.
    fn release(&mut self) {
        if self.waiting {
            let _ = self.replies.send(ViewReply::Go);
            self.waiting = false;
        }
    }

    /// Draws the picture again where it is out of date and shows it (opening the window for
    /// the first), lengthening the refresh interval to twenty times the time that took; breaks
    /// where the picture cannot be drawn (the view closes, the run goes on).
    fn refresh(&mut self) -> ControlFlow<()> {
        let (true, Some(frame), Some(bounds)) = (self.redraw, &self.current, self.bounds) else {
            if let Some(w) = self.window.as_mut() {
                w.update();
            }
            return ControlFlow::Continue(());
        };
        let started = std::time::Instant::now();
        let style = Style {
            log: matches!(self.field.as_str(), "eps_eq" | "eps_p"),
            field: self.field.clone(),
            width: 1000,
            view: View::Slice,
            range: None,
        };
        let drawn = render::frame_range(frame, &style).and_then(|range| {
            render::draw(
                frame,
                self.setup.spacing,
                bounds,
                range,
                &style,
                &self.setup.name,
            )
        });
        match drawn {
            Ok(p) => self.picture = Some(p),
            Err(e) => {
                eprintln!("note: the view closes: {e}; the run goes on");
                self.closed.store(true, Ordering::Relaxed);
                return ControlFlow::Break(());
            }
        }
        self.redraw = false;
        self.open_window();
        if let (Some(w), Some(p)) = (self.window.as_mut(), &self.picture) {
            let _ = w.update_with_buffer(&words(p), p.width as usize, p.height as usize);
        }
        let busy = started.elapsed().as_secs_f64() * 1e6;
        let interval = self.asked.max(20.0 * busy) as u64;
        self.interval.store(interval, Ordering::Relaxed);
        ControlFlow::Continue(())
    }

    /// Opens the window at the size of the picture, if it is not open and the view not closed;
    /// without one the view closes.
    fn open_window(&mut self) {
        if self.window.is_some() || self.closed.load(Ordering::Relaxed) {
            return;
        }
        let Some(p) = &self.picture else { return };
        let title = format!(
            "tisphi: {} (Space pause, N step, F field, S screenshot, Q close)",
            self.setup.name
        );
        match Window::new(
            &title,
            p.width as usize,
            p.height as usize,
            WindowOptions::default(),
        ) {
            Ok(w) => self.window = Some(w),
            Err(e) => {
                eprintln!("note: --view cannot open a window ({e}); the run goes on without it");
                self.closed.store(true, Ordering::Relaxed);
            }
        }
    }

    /// Follows the window: closed (or Q, Escape) it closes the view and lets the run go;
    /// otherwise the keys pressed act. Without a window, a closed view lets the run go.
    fn follow_window(&mut self) {
        let Some(w) = self.window.as_mut() else {
            if self.closed.load(Ordering::Relaxed) {
                self.release();
            }
            return;
        };
        if !w.is_open() || w.is_key_down(Key::Escape) || w.is_key_down(Key::Q) {
            self.closed.store(true, Ordering::Relaxed);
            self.window = None;
            self.release();
            return;
        }
        for key in w.get_keys_pressed(KeyRepeat::No) {
            self.press(key);
        }
    }

    /// Space pauses and resumes, N (or Right) lets a paused run take one step, F shows the next
    /// field, S saves a screenshot.
    fn press(&mut self, key: Key) {
        match key {
            Key::Space => {
                self.paused = !self.paused;
                if !self.paused {
                    self.release();
                }
            }
            Key::N | Key::Right if self.paused && self.waiting => {
                let _ = self.replies.send(ViewReply::Step);
                self.waiting = false;
            }
            Key::F => {
                if let Some(f) = self.next_field() {
                    self.field = f.to_string();
                    self.redraw = true;
                }
            }
            Key::S => self.screenshot(),
            _ => {}
        }
    }

    /// The next of [`FIELDS`] after the one shown that the frames hold.
    fn next_field(&self) -> Option<&'static str> {
        let at = FIELDS
            .iter()
            .position(|f| *f == self.field)
            .unwrap_or(FIELDS.len() - 1);
        (1..=FIELDS.len())
            .map(|k| FIELDS[(at + k) % FIELDS.len()])
            .find(|f| {
                self.current
                    .as_ref()
                    .is_some_and(|c| render::field_values(c, f).is_ok())
            })
    }

    /// Saves the picture shown into the output folder as `view_t<time>_<field>.png`.
    fn screenshot(&self) {
        if let (Some(p), Some(f)) = (&self.picture, &self.current) {
            let path = self
                .setup
                .out
                .join(format!("view_t{:.4}_{}.png", f.time, self.field));
            match render::write_png(&path, p) {
                Ok(()) => eprintln!("view: saved {}", path.display()),
                Err(e) => eprintln!("view: {e}"),
            }
        }
    }

    /// Saves the last picture shown where `--view-screenshot` asks for it.
    fn save_last_picture(&self) {
        if let (Some(path), Some(p)) = (&self.setup.last_picture, &self.picture)
            && let Err(e) = render::write_png(path, p)
        {
            eprintln!("view: {e}");
        }
    }
}
