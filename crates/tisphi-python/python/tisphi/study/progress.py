"""The progress of a study on stderr: cases done, running and failed, and the estimated time
to the end (tqdm's bar where tqdm is installed, a line per finished case where it is not)."""

from __future__ import annotations

import sys


class Progress:
    """`total` cases to run, of which `done_before` finished in an earlier run; silent if `quiet`."""

    def __init__(self, total: int, done_before: int, quiet: bool):
        self.total, self.done, self.failed, self.running = total, 0, 0, 0
        self.quiet = quiet
        self.bar = None
        if quiet or total == 0:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            print(f"study: {total} cases to run ({done_before} finished before)", file=sys.stderr)
            return
        self.bar = tqdm(total=total, unit="case", desc="study", file=sys.stderr, dynamic_ncols=True)
        self._show()

    def _show(self):
        if self.bar is not None:
            self.bar.set_postfix_str(f"running {self.running}, failed {self.failed}", refresh=True)

    def set_running(self, n: int) -> None:
        if n != self.running:
            self.running = n
            self._show()

    def finished(self, row: dict) -> None:
        self.done += 1
        self.failed += row["status"] != "ok"
        if self.bar is not None:
            self.bar.update(1)
            self._show()
            if row["status"] != "ok":
                self.bar.write(f"{row['case']} failed: {row.get('error')}", file=sys.stderr)
        elif not self.quiet:
            state = "ok" if row["status"] == "ok" else f"failed: {row.get('error')}"
            print(f"[{self.done}/{self.total}] {row['case']} {state} ({row['wall_seconds']:.1f} s)", file=sys.stderr)

    def note(self, text: str) -> None:
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
