//! The controller picker (`o` on the learning and test screens): the saved controllers
//! of `controllers/`, newest first, to test one greedily on the test screen.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget};
use std::path::{Path, PathBuf};

use super::widgets::DIM;

/// Where the workbench saves controllers and the picker looks for them.
pub const CONTROLLERS_DIR: &str = "controllers";

/// The open picker.
#[derive(Debug, Clone, PartialEq)]
pub struct Picker {
    /// The directory, as shown.
    dir: String,
    files: Vec<PathBuf>,
    selected: usize,
}

/// What a key in the picker asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Pick {
    Stay,
    Close,
    Load(PathBuf),
}

impl Picker {
    /// The `.toml` files of `dir`, newest first (then by name).
    pub fn open(dir: &Path) -> Picker {
        let mut files: Vec<(std::time::SystemTime, PathBuf)> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
            .map(|p| (std::fs::metadata(&p).and_then(|m| m.modified()).unwrap_or(std::time::UNIX_EPOCH), p))
            .collect();
        files.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
        let dir = dir.file_name().map_or_else(|| crate::error::path_label(dir), |f| f.to_string_lossy().into_owned());
        Picker { dir, files: files.into_iter().map(|(_, p)| p).collect(), selected: 0 }
    }

    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    pub(crate) fn on_key(&mut self, k: KeyEvent) -> Pick {
        let n = self.files.len();
        match k.code {
            KeyCode::Esc | KeyCode::Char('o') => Pick::Close,
            KeyCode::Up | KeyCode::Char('k') if n > 0 => {
                self.selected = (self.selected + n - 1) % n;
                Pick::Stay
            }
            KeyCode::Down | KeyCode::Char('j') if n > 0 => {
                self.selected = (self.selected + 1) % n;
                Pick::Stay
            }
            KeyCode::Enter => self.files.get(self.selected).map_or(Pick::Close, |p| Pick::Load(p.clone())),
            _ => Pick::Stay,
        }
    }

    pub(crate) fn render(&self, area: Rect, buf: &mut Buffer) {
        let w = 70.min(area.width);
        let h = (self.files.len() as u16 + 4).clamp(5, area.height.min(20));
        let r = Rect::new(area.x + (area.width - w) / 2, area.y + (area.height - h) / 2, w, h);
        Clear.render(r, buf);
        let rows = h.saturating_sub(4) as usize;
        let mut lines = Vec::new();
        if self.files.is_empty() {
            lines.push(Line::raw(format!(" no controller in {}/ yet: s on the learning screen saves one", self.dir)));
        } else {
            let top = self.selected.saturating_sub(rows.saturating_sub(1));
            for (k, p) in self.files.iter().enumerate().skip(top).take(rows) {
                let name = p.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
                let st = if k == self.selected { Style::new().add_modifier(Modifier::REVERSED) } else { Style::new() };
                lines.push(Line::from(Span::styled(format!(" {name} "), st)));
            }
        }
        lines.push(Line::raw(""));
        lines.extend(crate::tui::widgets::wrap(
            "↑↓ pick, enter: greedy test on the test arenas, esc: close",
            " ",
            DIM,
            usize::from(r.width).saturating_sub(3),
        ));
        Paragraph::new(lines)
            .block(Block::bordered().title(format!(" open a controller ({}/) ", self.dir)))
            .render(r, buf);
    }
}
