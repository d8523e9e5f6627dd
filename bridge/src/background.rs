//! A file written by a thread of its own: the recorder's loop hands the log's bytes over and
//! goes on. Writing to a disk that the kernel is busy flushing (a build writing beside it)
//! can block a process for most of a second; the loop must not stop that long — its GCS
//! heartbeat would stop with it, and at a virtual prototype's --speed 10 the vehicle's 3 s
//! failsafe is 0.3 s. The first write error is kept and told at the next write, flush or the
//! end.

use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

enum Job {
    /// Write these bytes at this offset.
    Write(u64, Vec<u8>),
    /// Push what the file holds to the kernel (and the disk at the end).
    Flush,
}

/// A file written in the background; `Write + Seek` over its own position.
pub struct BackgroundFile {
    jobs: Option<Sender<Job>>,
    thread: Option<JoinHandle<File>>,
    error: Arc<Mutex<Option<std::io::Error>>>,
    pos: u64,
    len: u64,
}

fn run(mut file: File, jobs: Receiver<Job>, error: &Mutex<Option<std::io::Error>>) -> File {
    for job in jobs {
        let r = match job {
            Job::Write(at, bytes) => file
                .seek(SeekFrom::Start(at))
                .and_then(|_| file.write_all(&bytes)),
            Job::Flush => file.flush(),
        };
        if let Err(e) = r
            && let Ok(mut slot) = error.lock()
            && slot.is_none()
        {
            *slot = Some(e);
        }
    }
    file
}

impl BackgroundFile {
    /// Write `file` from a thread of its own.
    pub fn new(file: File) -> Self {
        let (tx, rx) = channel();
        let error = Arc::new(Mutex::new(None));
        let e = Arc::clone(&error);
        let thread = std::thread::spawn(move || run(file, rx, &e));
        Self {
            jobs: Some(tx),
            thread: Some(thread),
            error,
            pos: 0,
            len: 0,
        }
    }

    fn failed(&self) -> std::io::Result<()> {
        match self.error.lock().ok().and_then(|mut e| e.take()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn send(&self, job: Job) -> std::io::Result<()> {
        self.failed()?;
        self.jobs
            .as_ref()
            .and_then(|j| j.send(job).ok())
            .ok_or_else(|| std::io::Error::other("the log's writer thread has stopped"))
    }

    /// Wait until everything handed over is written; the file back (to sync it).
    pub fn finish(mut self) -> std::io::Result<File> {
        drop(self.jobs.take());
        let file = self
            .thread
            .take()
            .and_then(|t| t.join().ok())
            .ok_or_else(|| std::io::Error::other("the log's writer thread failed"))?;
        self.failed()?;
        Ok(file)
    }
}

impl Write for BackgroundFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.send(Job::Write(self.pos, buf.to_vec()))?;
        self.pos += buf.len() as u64;
        self.len = self.len.max(self.pos);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.send(Job::Flush)
    }
}

impl Seek for BackgroundFile {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let at = match to {
            SeekFrom::Start(n) => Some(n),
            SeekFrom::End(d) => self.len.checked_add_signed(d),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
        };
        self.pos = at.ok_or_else(|| {
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "seek before the start")
        })?;
        Ok(self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    #[test]
    fn writes_in_order_at_their_offsets_and_gives_the_file_back_whole() {
        let path = std::env::temp_dir().join(format!("vbs-bg-{}", std::process::id()));
        let mut w = BackgroundFile::new(File::create(&path).unwrap());
        w.write_all(b"hello world").unwrap();
        w.seek(SeekFrom::Start(6)).unwrap();
        w.write_all(b"WORLD").unwrap();
        assert_eq!(w.seek(SeekFrom::End(0)).unwrap(), 11);
        w.write_all(b"!").unwrap();
        w.flush().unwrap();
        w.finish().unwrap();
        let mut s = String::new();
        File::open(&path).unwrap().read_to_string(&mut s).unwrap();
        assert_eq!(s, "hello WORLD!");
        std::fs::remove_file(&path).unwrap();
    }
}
