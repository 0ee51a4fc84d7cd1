//! The machine's CPU time from `/proc/stat` (Linux): how busy all its cores were between two
//! readings, for `ww bench pipeline`'s CPU columns.

/// The first line of `/proc/stat`: every CPU's time, in clock ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuTicks {
    /// Ticks spent running anything (user, nice, system, interrupts, a guest).
    pub busy: u64,
    /// Every tick, idle, waiting and stolen by the hypervisor included.
    pub total: u64,
    /// Ticks the hypervisor gave to other machines.
    pub steal: u64,
}

/// Clock ticks a second in `/proc/stat` (`USER_HZ`, 100 on every Linux ABI).
pub const TICKS_PER_SECOND: f64 = 100.0;

impl CpuTicks {
    /// Now (None where there is no `/proc/stat`).
    pub fn read() -> Option<Self> {
        Self::parse(&std::fs::read_to_string("/proc/stat").ok()?)
    }

    /// The `cpu` line of a `/proc/stat` text: user nice system idle iowait irq softirq steal
    /// (and guest time, already inside user and nice).
    pub fn parse(text: &str) -> Option<Self> {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some("cpu"))?;
        let v: Vec<u64> = line.split_whitespace().skip(1).map(str::parse).collect::<Result<_, _>>().ok()?;
        let field = |i: usize| v.get(i).copied().unwrap_or(0);
        if v.len() < 4 {
            return None;
        }
        let (idle, iowait, steal) = (field(3), field(4), field(7));
        let busy = field(0) + field(1) + field(2) + field(5) + field(6);
        Some(Self { busy, total: busy + idle + iowait + steal, steal })
    }

    /// The share of all cores' time busy since `earlier`, and the busy CPU seconds.
    pub fn since(&self, earlier: &CpuTicks) -> (f64, f64) {
        let total = self.total.saturating_sub(earlier.total);
        let busy = self.busy.saturating_sub(earlier.busy);
        let share = if total == 0 { 0.0 } else { busy as f64 / total as f64 };
        (share, busy as f64 / TICKS_PER_SECOND)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_line_is_read_and_differenced() {
        let before = "cpu  100 20 30 800 5 1 4 40 0 0\ncpu0 50 10 15 400 2 0 2 20 0 0\nintr 1\n";
        let after = "cpu  250 70 60 900 5 1 9 50 0 0\ncpu0 1 1 1 1 1 1 1 1 0 0\n";
        let (a, b) = (CpuTicks::parse(before).unwrap(), CpuTicks::parse(after).unwrap());
        assert_eq!(a, CpuTicks { busy: 155, total: 1000, steal: 40 });
        assert_eq!(b.busy, 390);
        // 235 busy ticks of 235 + 100 idle + 10 stolen.
        let (share, seconds) = b.since(&a);
        assert!((share - 235.0 / 345.0).abs() < 1e-12, "{share}");
        assert!((seconds - 2.35).abs() < 1e-12, "{seconds}");
        assert_eq!(CpuTicks::parse("intr 1 2\n"), None);
        assert_eq!(CpuTicks::parse("cpu 1 2 x 4\n"), None);
        assert_eq!(CpuTicks::parse("cpu 1 2\n"), None);
    }

    #[test]
    fn this_machine_counts_forward() {
        let Some(a) = CpuTicks::read() else { return };
        let b = CpuTicks::read().unwrap();
        assert!(a.total > 0 && a.busy <= a.total, "{a:?}");
        assert!(b.total >= a.total && b.busy >= a.busy, "{a:?} then {b:?}");
    }
}
