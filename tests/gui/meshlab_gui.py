"""One MeshLab desktop session on the virtual display, driven the way a user drives it: menus
are read off the screen and clicked by their text, dialogs are recognised by their titles, and
buttons are found by their labels."""

from __future__ import annotations

import re
import subprocess
import time
from pathlib import Path

import numpy as np
from PIL import Image
from screen import RUN_DIR, Processes, Screen, Window, Word, find_text, icon_row, normalise, runs, wait_for

APP_CLASS = "meshlab"
MAIN_TITLE = "MeshLab 2025.07"
FILTERS_MENU = "Filters"
#: The tabs of a layer's rendering options, in their order under the layer list.
RENDERING_TABS = ("bounding box", "points", "wireframe", "solid", "selection", "edge decorators")


class MeshLabError(AssertionError):
    pass


class MeshLab:
    """MeshLab started on one mesh; its stdout (the LOG: lines) goes to a file."""

    def __init__(self, screen: Screen, procs: Processes, mesh_in_root: str, name: str, home: str):
        self.screen = screen
        self.procs = procs
        self.name = name
        self.log_path = screen.chroot.host(f"{RUN_DIR}/{name}.log")
        self._log = open(self.log_path, "wb")
        argv = screen.chroot.argv(
            ["meshlab", mesh_in_root],
            {
                "DISPLAY": screen.display,
                "HOME": home,
                "XDG_RUNTIME_DIR": f"{RUN_DIR}/xdg",
                "LIBGL_ALWAYS_SOFTWARE": "1",
                "QT_QPA_PLATFORM": "xcb",
            },
        )
        self._popups: list[Window] = []
        self.proc = procs.start(argv, stdout=self._log, stderr=subprocess.STDOUT)
        wait_for(self._main_window, 60, "MeshLab's main window")
        self.wait_log(r"All files opened", 0, 60)
        # No window manager: put the window over the whole screen and give it the keyboard.
        self.main = wait_for(self._full_screen, 20, "MeshLab's main window to fill the screen", 0.5)
        self.focus_main()

    def _full_screen(self) -> Window | None:
        w = self._main_window()
        if w is not None and (w.x, w.y, w.w, w.h) == (0, 0, *self.screen.size):
            return w
        if w is not None:
            self.screen.xdotool("windowmove", str(w.id), "0", "0")
            self.screen.xdotool("windowsize", str(w.id), *map(str, self.screen.size))
        return None

    # -- state ------------------------------------------------------------------------------

    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        self.procs.stop(self.proc)
        self._log.close()

    def log(self) -> list[str]:
        """MeshLab's LOG: lines so far, without the prefix and level."""
        text = self.log_path.read_text(errors="replace")
        return [re.sub(r"^LOG: \d+ ", "", ln) for ln in text.splitlines() if ln.startswith("LOG:")]

    def wait_log(self, pattern: str, since: int, timeout: float = 120) -> str:
        def found():
            if not self.alive():
                raise MeshLabError(
                    f"MeshLab exited (code {self.proc.returncode}) while waiting for "
                    f"a log line matching {pattern!r}"
                )
            for line in self.log()[since:]:
                if re.search(pattern, line):
                    return line
            return None

        return wait_for(found, timeout, f"a MeshLab log line matching {pattern!r}")

    def windows(self) -> list[Window]:
        return self.screen.windows(APP_CLASS)

    def window_named(self, name: str, exact: bool = True) -> Window | None:
        for w in self.windows():
            if (w.name == name) if exact else w.name.startswith(name):
                return w
        return None

    def wait_window(self, name: str, exact: bool = True, timeout: float = 20) -> Window:
        def found():
            if not self.alive():
                raise MeshLabError(
                    f"MeshLab exited (code {self.proc.returncode}) while waiting for the window {name!r}"
                )
            return self.window_named(name, exact)

        return wait_for(found, timeout, f"the window {name!r}")

    def wait_gone(self, win: Window, timeout: float = 20) -> None:
        wait_for(lambda: win.id not in {w.id for w in self.windows()}, timeout, f"{win.name!r} to close")

    def _main_window(self) -> Window | None:
        if not self.alive():
            raise MeshLabError(f"MeshLab exited (code {self.proc.returncode}); log: {self.log_path}")
        return self.window_named(MAIN_TITLE, exact=False)

    def focus_main(self) -> None:
        self.main = self._main_window() or self.main
        self.screen.focus(self.main)

    def new_popup(self, before: set[int], timeout: float = 10) -> Window:
        """A window that appeared after `before` was taken (menus are unnamed top-level popups)."""

        def found():
            new = [w for w in self.windows() if w.id not in before and w.w > 10 and w.h > 10]
            return max(new, key=lambda w: w.id) if new else None

        return wait_for(found, timeout, "a menu to open")

    # -- menus --------------------------------------------------------------------------------

    def open_menu(self, path: list[str]) -> tuple[list[Window], list[Word]]:
        """Opens the menu bar entry path[0], then each submenu in path[1:], each found by reading
        the open menu; returns the open popups and the lines of the last one."""
        self.close_menus()
        self.focus_main()
        bar = self.screen.read((self.main.x, self.main.y, self.main.x + self.main.w, self.main.y + 24))
        entry = find_text(bar, path[0], 0.8)
        if entry is None:
            raise MeshLabError(f"no {path[0]!r} in the menu bar (read: {[w.text for w in bar]})")
        popups: list[Window] = []
        before = {w.id for w in self.windows()}
        self.screen.click(entry.center)
        popups.append(self.new_popup(before))
        self._popups = list(popups)
        lines = self.read_popup(popups[-1])
        for name in path[1:]:
            item = find_text(lines, name, 0.9)
            if item is None:
                raise MeshLabError(f"no {name!r} in the menu (read: {[w.text for w in lines]})")
            before = {w.id for w in self.windows()}
            self.screen.click(item.center)
            popups.append(self.new_popup(before))
            self._popups = list(popups)
            lines = self.read_popup(popups[-1])
        return popups, lines

    def read_popup(self, popup: Window) -> list[Word]:
        time.sleep(0.3)  # menus fade in
        return self.screen.read(popup.box, lines=True)

    def close_menus(self) -> None:
        """Escape from the menus that open_menu opened and that are still open."""
        for _ in range(len(self._popups) + 1):
            ids = {w.id for w in self.windows()}
            self._popups = [p for p in self._popups if p.id in ids]
            if not self._popups:
                return
            self.screen.key("Escape")
            time.sleep(0.2)
        raise MeshLabError("the menus do not close")

    def click_menu_item(self, path: list[str], item: str) -> Window:
        """Opens the menu path and clicks `item` in its last submenu."""
        popups, lines = self.open_menu(path)
        found = find_text(lines, item, 0.95)
        if found is None:
            raise MeshLabError(f"no {item!r} in {' > '.join(path)} (read: {[w.text for w in lines]})")
        self.screen.click(found.center)
        return popups[-1]

    # -- dialogs ------------------------------------------------------------------------------

    def read(self, win: Window, lines: bool = False) -> list[Word]:
        return self.screen.read(win.box, lines=lines)

    def button(self, win: Window, label: str) -> Word:
        """The lowest word `label` in a window: dialogs have their buttons at the bottom, below any
        description text that might contain the same word."""
        words = [w for w in self.read(win) if normalise(w.text).strip(".:()[]") == label.lower()]
        if not words:
            raise MeshLabError(f"no button {label!r} in the window {win.name!r}")
        return max(words, key=lambda w: w.y)

    def filter_dialog(self, menu_path: list[str], filter_name: str) -> Window:
        self.click_menu_item(menu_path, filter_name)
        return self.wait_window(filter_name)

    def apply_dialog(
        self, dialog: Window, filter_name: str, timeout: float = 300
    ) -> tuple[str, Window | None]:
        """Clicks Apply in a filter's dialog; returns ("applied", None) when MeshLab logs that it
        applied the filter, or ("failed", message box) when it shows its failure dialog."""
        since = len(self.log())
        self.screen.click(self.button(dialog, "Apply").center)
        applied = re.escape(f"Applied filter: {filter_name}")

        def outcome():
            if not self.alive():
                raise MeshLabError(f"MeshLab exited (code {self.proc.returncode}) applying {filter_name!r}")
            if any(re.search(applied, ln) for ln in self.log()[since:]):
                return ("applied", None)
            box = self.window_named("Filter Failure")
            return ("failed", box) if box else None

        return wait_for(outcome, timeout, f"{filter_name!r} to finish")

    def dismiss(self, box: Window) -> None:
        self.screen.focus(box)
        self.screen.key("Return")
        self.wait_gone(box)

    def close_dialog(self, dialog: Window) -> None:
        self.screen.click(self.button(dialog, "Close").center)
        self.wait_gone(dialog)

    def check_responsive(self) -> None:
        """MeshLab is running, its main window is there, and it opens its Filters menu."""
        if not self.alive():
            raise MeshLabError(f"MeshLab exited (code {self.proc.returncode})")
        if self._main_window() is None:
            raise MeshLabError("MeshLab's main window is gone")
        popups, lines = self.open_menu([FILTERS_MENU])
        if find_text(lines, "Show current filter script", 0.85) is None:
            raise MeshLabError("the Filters menu did not open as expected")
        self.close_menus()

    # -- the 3D view and the layer panel ----------------------------------------------------
    # Boxes as parts of the main window, which fills the screen.

    def view_box(self) -> tuple[int, int, int, int]:
        """The 3D view, without the info bar at its bottom."""
        m = self.main
        return (m.x, m.y + int(0.07 * m.h), m.x + int(0.72 * m.w), m.y + int(0.86 * m.h))

    def layer_panel(self) -> tuple[int, int, int, int]:
        """The layer list right of the 3D view; a row reads "<arrow> <eye> <id> <label> <icons>"."""
        m = self.main
        return (m.x + int(m.w * 0.73), m.y + int(m.h * 0.05), m.x + m.w, m.y + int(m.h * 0.40))

    def options_panel(self) -> tuple[int, int, int, int]:
        """The current layer's rendering options under the layer list: its label, a bar of tabs
        (RENDERING_TABS, icons only), the tab's settings and "apply to all visible layers"."""
        m = self.main
        return (m.x + int(m.w * 0.73), m.y + int(m.h * 0.40), m.x + m.w, m.y + int(m.h * 0.75))

    def layer_rows(self) -> list[Word]:
        """The layer panel's rows as read (the current layer's, white on blue, may not read)."""
        return self.screen.read(self.layer_panel(), lines=True)

    def layer_eyes(self) -> list[tuple[int, int]]:
        """The centres of the visible layers' eye icons, top to bottom: the green blobs in the left
        fifth of the layer panel (a hidden layer's eye is grey)."""
        x0, y0, x1, y1 = self.layer_panel()
        a = np.asarray(self.screen.screenshot((x0, y0, x0 + (x1 - x0) // 5, y1)).convert("RGB")).astype(int)
        r, g, b = a[..., 0], a[..., 1], a[..., 2]
        green = (g > r + 40) & (g > b + 40)
        eyes = []
        for top, bottom in runs(np.nonzero(green.any(axis=1))[0], 3):
            xs = np.nonzero(green[top : bottom + 1].any(axis=0))[0]
            eyes.append((x0 + int(xs.mean()), y0 + (top + bottom) // 2))
        return eyes

    def hide_layer(self, index: int, layers: int) -> None:
        """Clicks the eye of layer `index` (0 the top row) while all `layers` layers are shown, and
        waits for that eye to close."""
        eyes = self.layer_eyes()
        if len(eyes) != layers:
            raise MeshLabError(
                f"the layer panel shows {len(eyes)} open eyes, not one for each of {layers} layers"
            )
        self.screen.click(eyes[index])
        wait_for(lambda: len(self.layer_eyes()) == layers - 1, 10, f"the eye of layer {index} to close")

    def select_layer(self, label: str) -> None:
        """Makes a layer the current one by clicking the end of its row's text, in its label."""
        row = next((ln for ln in self.layer_rows() if normalise(label) in normalise(ln.text)), None)
        if row is None:
            raise MeshLabError(f"no layer {label!r} in the layer panel")
        self.screen.click((row.x + row.w - 6, row.center[1]))

    def rendering_tab(self, name: str, shows: str) -> list[Word]:
        """Opens a tab of the current layer's rendering options (found as the row of tab icons)
        and waits for the word `shows` of that tab; returns the words of the options panel."""
        box = self.options_panel()
        tabs = icon_row(self.screen.screenshot(box), len(RENDERING_TABS))
        if tabs is None:
            raise MeshLabError(f"no row of {len(RENDERING_TABS)} tab icons in the rendering options")
        x, y = tabs[RENDERING_TABS.index(name)]
        self.screen.click((box[0] + x, box[1] + y))

        def opened():
            words = self.screen.read(box)
            return words if find_text(words, shows, 0.8) else None

        return wait_for(opened, 10, f"the {name} tab of the rendering options to show {shows!r}")

    @staticmethod
    def word_on_row(words: list[Word], row_label: str, text: str) -> Word:
        """The word `text` right of the word `row_label` on its row (a button of a settings row)."""
        label = find_text(words, row_label, 0.8)
        if label is None:
            raise MeshLabError(f"no {row_label!r} in {[w.text for w in words]}")
        on_row = [
            w for w in words if abs(w.center[1] - label.center[1]) <= label.h and w.x > label.x + label.w
        ]
        found = find_text(on_row, text, 0.75)
        if found is None:
            raise MeshLabError(f"no {text!r} right of {row_label!r} (read there: {[w.text for w in on_row]})")
        return found

    def zoom(self, steps: int) -> None:
        """Mouse-wheel steps over the 3D view (positive: closer)."""
        m = self.main
        self.screen.xdotool("mousemove", str(m.x + int(m.w * 0.36)), str(m.y + int(m.h * 0.45)))
        button = "5" if steps > 0 else "4"  # MeshLab: wheel down comes closer
        for _ in range(abs(steps)):
            self.screen.xdotool("click", button)
            time.sleep(0.1)

    def vertex_counts(self) -> tuple[int, int] | None:
        """(current layer, all layers) from the info bar at the bottom of the 3D view, which reads
        "Vertices: 8,356 (11,675)" once there are several layers."""
        m = self.main = self._main_window() or self.main
        bar = self.screen.read(
            (m.x + m.w // 4, m.y + int(m.h * 0.86), m.x + int(m.w * 0.72), m.y + int(m.h * 0.97)), lines=True
        )
        for line in bar:
            hit = re.search(r"Vertices\s*[:;]?\s*([\d,.]+)\s*\(([\d,.]+)\)", line.text)
            if hit:
                return tuple(int(re.sub(r"[,.]", "", g)) for g in hit.groups())
        return None

    # -- files ------------------------------------------------------------------------------

    def export(self, path_in_root: str) -> list[str]:
        """File > Export Mesh (Ctrl+Shift+E) of the current layer as PLY with vertex flags (the
        selection), quality and every custom vertex attribute ticked; returns those attributes."""
        self.close_menus()
        self.focus_main()
        self.screen.key("ctrl+shift+e")
        save = self.wait_window('Save "', exact=False)
        self.screen.focus(save)
        self.screen.key("ctrl+a")
        self.screen.type(path_in_root)
        self.screen.key("Return")
        opts = self.wait_window("Choose Saving Options", exact=False)
        time.sleep(0.3)
        words = self.read(opts)
        flags = [w for w in words if normalise(w.text) == "flags"]
        if not flags:
            raise MeshLabError("no 'Flags' check box in the saving options")
        self.toggle(min(flags, key=lambda w: w.x).center)  # the Vert column comes first
        attributes = []
        for line in self.read(opts, lines=True):
            # "V(f): name" (OCR may read "V(f)" as "Vif)")
            m = re.match(r"^V\S{0,4}\s*[:;]\s*([A-Za-z_]\w*)$", line.text.strip())
            if m:
                attributes.append(m.group(1))
                self.toggle(self.check_box_right_of(line))
        since = len(self.log())
        # OK is the default button (OCR does not read its two letters reliably)
        self.screen.focus(opts)
        self.screen.key("Return")
        self.wait_log(re.escape(f"Saved Mesh {path_in_root}"), since, 60)
        return attributes

    def toggle(self, xy: tuple[int, int]) -> None:
        """Clicks a check box (the exported file's header shows whether it took)."""
        self.screen.click(xy)

    def check_box_right_of(self, label: Word) -> tuple[int, int]:
        """The centre of the check box that follows a label on its row (the first column right
        of the label with a dark vertical run as tall as a box border)."""
        y0, y1 = label.y - 4, label.y + label.h + 4
        strip = self.screen.screenshot((label.x + label.w + 2, y0, label.x + label.w + 80, y1)).convert("L")
        px = strip.load()
        for x in range(strip.width):
            dark = sum(1 for y in range(strip.height) if px[x, y] < 190)
            if dark >= 8:
                return (label.x + label.w + 2 + x + 6, (y0 + y1) // 2)
        raise MeshLabError(f"no check box right of {label.text!r}")

    def open_dialog_file(self, title: str, path_in_root: str) -> None:
        dlg = self.wait_window(title)
        self.screen.focus(dlg)
        self.screen.key("ctrl+a")
        self.screen.type(path_in_root)
        self.screen.key("Return")
        self.wait_gone(dlg)

    def save_screenshot(self, path: Path, box: tuple[int, int, int, int] | None = None) -> Path:
        img: Image.Image = self.screen.screenshot(box)
        path.parent.mkdir(parents=True, exist_ok=True)
        img.save(path, optimize=True)
        return path
