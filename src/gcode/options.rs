//! How to read a program: which codes switch the dispenser and when they take
//! effect, how dwells are written, what the pump delivers. A machine profile
//! builds these from its own command strings (`ReadOptions::from_commands`),
//! so that a program is read back under the profile that wrote it
//! (`docs/programs.md`, Machine profiles and Import).

use super::canon::Timing;
use super::parse::parse_line;

/// Length units of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Units {
    /// G21.
    Mm,
    /// G20.
    Inch,
}

impl Units {
    /// Millimetres in one unit.
    pub fn mm(self) -> f64 {
        match self {
            Units::Mm => 1.0,
            Units::Inch => 25.4,
        }
    }
}

/// Which words give a dwell's (G4) time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DwellWords {
    /// `G4 P<seconds>`: LinuxCNC, grbl.
    PSeconds,
    /// `G4 P<milliseconds>` or `G4 S<seconds>`: Marlin.
    PMillisecondsSSeconds,
    /// `G04 X<seconds>` or `G04 P<milliseconds>`: Fanuc style.
    XSecondsPMilliseconds,
}

/// How a number without a decimal point reads (Fanuc's "decimal point
/// input" parameter; `docs/programs.md`, Import, dialect rules).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DecimalInput {
    /// `X383` is 383 mm, like `X383.` (LinuxCNC, grbl, Marlin; Fanuc's
    /// "calculator" input).
    Calculator,
    /// `X383` is 383 least increments (0.001 mm, 0.0001 inch) and `G04 X200`
    /// is 0.2 s; `X383.` is 383 mm. Fanuc's default.
    Increment,
}

/// A dialect's rules that change numbers or accept extra codes: data, set
/// from the profile's dialect (`ReadOptions::with_dialect`).
#[derive(Debug, Clone, PartialEq)]
pub struct DialectRules {
    pub decimal_input: DecimalInput,
    /// Codes that move no material, accepted and listed (`"M400"`, `"G5.1 Q1"`, `"$H"`).
    pub housekeeping: Vec<&'static str>,
    /// `G28` homes the machine (Marlin, grbl): the named axes, or all, go
    /// to machine zero. Otherwise LinuxCNC's G28 with its stored position.
    pub g28_homes: bool,
    /// M codes that end the program besides M2 and M30 (Fanuc's `M99`).
    pub extra_end: Vec<u32>,
    /// The on-code whose S word is a PWM duty cycle (Marlin's `M106`).
    pub pwm: Option<Pwm>,
}

/// An on-code whose S word is a PWM duty cycle: a valve on that output
/// delivers that fraction of full flow (`docs/programs.md`, Import,
/// dialect rules). Marlin's `M106`: `S0`–`S255`, whole numbers (Marlin
/// reads S as an unsigned integer), larger values held at 255, no S means
/// 255, and `S0` switches the output off. LinuxCNC's `M3 S` is a spindle
/// speed in rpm (a valve on the spindle enable opens whatever it is), and
/// grbl's PWM spindle is modal `S` scaled by the machine's `$30`, which a
/// profile states as an `analog` dispenser: neither has this rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pwm {
    pub m: u32,
    /// The S of full duty, which is also what the code means without an S.
    pub full: f64,
}

impl DialectRules {
    /// The rules of a dialect by its profile name; LinuxCNC's for others.
    pub fn of(dialect: &str) -> DialectRules {
        let mut rules = DialectRules {
            decimal_input: DecimalInput::Calculator,
            housekeeping: Vec::new(),
            g28_homes: false,
            extra_end: Vec::new(),
            pwm: None,
        };
        match dialect {
            "marlin" => {
                rules.housekeeping =
                    vec!["M82", "M83", "M84", "M104", "M109", "M140", "M190", "M400"];
                rules.g28_homes = true;
                rules.pwm = Some(Pwm {
                    m: 106,
                    full: 255.0,
                });
            }
            "grbl" => {
                rules.housekeeping = vec!["$H", "$X"];
            }
            "fanuc" => {
                rules.decimal_input = DecimalInput::Increment;
                rules.housekeeping = vec!["G5.1", "G8"];
                rules.extra_end = vec![99];
            }
            _ => {}
        }
        rules
    }
}

/// One M code that switches the dispenser.
#[derive(Debug, Clone, PartialEq)]
pub struct DispenserCode {
    /// The M number (`106` for `M106 S255`).
    pub m: u32,
    /// A P word that must match too (`M64 P0`: output 0), if the command has one.
    pub p: Option<f64>,
    /// The command's S word (`M106 S255`, `M3 S1000`), if it has one: the
    /// block's S then belongs to the command and is not reported as ignored.
    /// Under a PWM rule (`DialectRules::pwm`) the profile's `rate` is the
    /// flow at this duty.
    pub s: Option<f64>,
    pub timing: Timing,
    /// The command as the profile wrote it, for messages.
    pub command: String,
}

impl DispenserCode {
    /// Whether a block's M number and P word are this command.
    pub fn matches(&self, m: u32, p: Option<f64>) -> bool {
        self.m == m && self.p.is_none_or(|want| p == Some(want))
    }
}

/// Blocks executed before a program is taken to loop forever.
pub const DEFAULT_MAX_BLOCKS: u64 = 10_000_000;

/// A rapid speed for options built without a profile (mm/min).
pub const DEFAULT_RAPID_MM_PER_MIN: f64 = 10_000.0;
/// How a program commands the dispenser's setpoint: the `word` (`Q`, `S`)
/// of the M code `m` (`M68 E0 Q…`, with the `selector` word `E0`), or,
/// when `m` is `None`, the word wherever it stands (grbl's modal `S`).
#[derive(Debug, Clone, PartialEq)]
pub struct SetpointWord {
    pub m: Option<u32>,
    pub selector: Option<(char, f64)>,
    pub word: char,
}

/// Everything the reader needs to know about the machine.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    pub dispenser_on: Vec<DispenserCode>,
    pub dispenser_off: Vec<DispenserCode>,
    /// LinuxCNC digital output of the dispenser: `M62`/`M63 P n` (at the start
    /// of the next motion) and `M64`/`M65 P n` (at once) all switch it,
    /// whichever of them the profile emits itself.
    pub linuxcnc_output: Option<u32>,
    pub dwell: DwellWords,
    /// What the pump delivers while on (mm³/s): time becomes volume.
    pub rate_mm3_per_s: f64,
    /// The operator's block-delete switch: `true` skips lines that start
    /// with `/`. Off by default, as in LinuxCNC.
    pub block_delete: bool,
    /// Units before the program sets any (controllers start in mm by default).
    pub default_units: Units,
    /// Largest distance (mm) between an arc and the chords it is cut into
    /// when a `Path` is made (`docs/programs.md`: 0.01 mm by default).
    pub chord_tolerance_mm: f64,
    /// The machine's rapid speed (mm/min): a G0 with the dispenser on lays
    /// material as a feed move at this speed.
    pub rapid_mm_per_min: f64,
    /// The dialect's number rules and extra codes.
    pub dialect: DialectRules,
    /// Blocks executed before the reader gives up on a program that never
    /// ends (an O-word loop): 10 million by default.
    pub max_blocks: u64,
    /// An analog dispenser's setpoint, read as `Canon::Setpoint`.
    pub setpoint: Option<SetpointWord>,
    /// The letter of a pump axis (`E`, `A`, `W`), read as `Canon::Pump`.
    pub pump_axis: Option<char>,
}

/// A dispenser command string that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("dispenser command {command:?}: {message}")]
pub struct OptionsError {
    pub command: String,
    pub message: String,
}

impl ReadOptions {
    /// Options with no dispenser codes: every M code that is not a stop,
    /// spindle, coolant or tool change is refused, and nothing is laid.
    pub fn new(rate_mm3_per_s: f64) -> ReadOptions {
        ReadOptions {
            dispenser_on: Vec::new(),
            dispenser_off: Vec::new(),
            linuxcnc_output: None,
            dwell: DwellWords::PSeconds,
            rate_mm3_per_s,
            block_delete: false,
            default_units: Units::Mm,
            chord_tolerance_mm: 0.01,
            rapid_mm_per_min: DEFAULT_RAPID_MM_PER_MIN,
            dialect: DialectRules::of("linuxcnc"),
            max_blocks: DEFAULT_MAX_BLOCKS,
            setpoint: None,
            pump_axis: None,
        }
    }

    /// The options with a dialect's rules (`"linuxcnc"`, `"grbl"`, `"marlin"`, `"fanuc"`).
    pub fn with_dialect(mut self, dialect: &str) -> ReadOptions {
        self.dialect = DialectRules::of(dialect);
        self
    }

    /// Options from a profile's on and off command strings (`"M64 P0"`,
    /// `"M8"`, `"M106 S255"`, `"M3 S1000"`); several may switch each way.
    /// `synchronised` says whether the profile's own codes act at the start
    /// of the next motion; LinuxCNC's `M62`–`M65` carry their own timing,
    /// and naming any of them selects that output for all four.
    pub fn from_commands(
        on: &[&str],
        off: &[&str],
        synchronised: bool,
        dwell: DwellWords,
        rate_mm3_per_s: f64,
    ) -> Result<ReadOptions, OptionsError> {
        let timing = if synchronised {
            Timing::NextMotion
        } else {
            Timing::Immediate
        };
        let mut options = ReadOptions {
            dwell,
            ..ReadOptions::new(rate_mm3_per_s)
        };
        for (commands, is_on) in [(on, true), (off, false)] {
            for command in commands {
                let code = dispenser_code(command, timing)?;
                if let Some(output) = linuxcnc_output(&code)? {
                    if options.linuxcnc_output.is_some_and(|o| o != output) {
                        return Err(OptionsError {
                            command: command.to_string(),
                            message: "names a different output than another dispenser command"
                                .into(),
                        });
                    }
                    options.linuxcnc_output = Some(output);
                } else if is_on {
                    options.dispenser_on.push(code);
                } else {
                    options.dispenser_off.push(code);
                }
            }
        }
        // `M4` opens a dispenser on the spindle as `M3` does: LinuxCNC turns
        // the spindle, and so the valve, on either way (spec: Import).
        let m3 = options.dispenser_on.iter().find(|c| c.m == 3).cloned();
        let m4_named = options
            .dispenser_on
            .iter()
            .chain(&options.dispenser_off)
            .any(|c| c.m == 4);
        if let Some(m3) = m3.filter(|_| !m4_named) {
            options.dispenser_on.push(DispenserCode {
                m: 4,
                command: m3.command.replacen('3', "4", 1),
                ..m3
            });
        }
        if options.dispenser_on.is_empty() != options.dispenser_off.is_empty() {
            return Err(OptionsError {
                command: format!("{on:?} / {off:?}"),
                message: "a dispenser needs both an on and an off command".into(),
            });
        }
        Ok(options)
    }
}

fn dispenser_code(command: &str, timing: Timing) -> Result<DispenserCode, OptionsError> {
    let err = |message: String| OptionsError {
        command: command.to_string(),
        message,
    };
    let block = parse_line(command.as_bytes(), 1).map_err(|e| err(e.to_string()))?;
    let mut m = None;
    let mut p = None;
    let mut s = None;
    for word in &block.words {
        match word.letter {
            'M' if m.is_none() => m = Some(word),
            'P' if p.is_none() => p = Some(word.value),
            'S' if s.is_none() => s = Some(word.value),
            other => {
                return Err(err(format!(
                    "expected one M code with optional P and S words, found {other}{}",
                    word.text.trim()
                )));
            }
        }
    }
    let m = m.ok_or_else(|| err("expected an M code such as M8 or M64 P0".into()))?;
    if m.value.fract() != 0.0 || m.value < 0.0 || m.value > 1e6 {
        return Err(err(format!("M{} is not an M code number", m.text.trim())));
    }
    Ok(DispenserCode {
        m: m.value as u32,
        p,
        s,
        timing,
        command: command.trim().to_string(),
    })
}

/// The output number of a LinuxCNC `M62`–`M65` command, if it is one.
fn linuxcnc_output(code: &DispenserCode) -> Result<Option<u32>, OptionsError> {
    if !(62..=65).contains(&code.m) {
        return Ok(None);
    }
    match code.p {
        Some(p) if p >= 0.0 && p.fract() == 0.0 && p < 1e6 => Ok(Some(p as u32)),
        _ => Err(OptionsError {
            command: code.command.clone(),
            message: "M62 to M65 need the output number as P (e.g. M64 P0)".into(),
        }),
    }
}
