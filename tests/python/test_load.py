"""Loading scenarios: files, built-in names, dicts and overrides, all through the C++ loader,
with the same error messages as the CLI."""
import pathlib
import re
import tomllib
import unittest

import hydrosteer
from support import SCENARIOS, cli, scratch

# "file:line:column: " or "file:line: " at the start of an io::InputError message.
POSITION = re.compile(r"^.*?:\d+(:\d+)?: ")


class LoadTest(unittest.TestCase):
    def test_file_and_builtin(self):
        s = hydrosteer.load(SCENARIOS / "paper_4_2_1_no_disturbance.toml")
        self.assertEqual(s.name, "paper_4_2_1_no_disturbance")
        self.assertEqual(s.controller, "absmc-do")
        self.assertEqual(hydrosteer.load("nominal").controller, "proportional")
        self.assertIn("nominal", hydrosteer.builtin_scenarios())
        self.assertIn("pid", hydrosteer.controller_types())

    def test_bad_key_in_a_file_raises_the_cli_message(self):
        with scratch() as tmp:
            path = pathlib.Path(tmp) / "bad.toml"
            path.write_text("[plant.load]\nmas_kg = 120.0\n")
            with self.assertRaises(hydrosteer.InputError) as raised:
                hydrosteer.load(path)
            message = str(raised.exception)
            self.assertTrue(message.startswith(f"{path}:2:"), message)
            self.assertIn("mas_kg", message)
            self.assertIn("mass_kg", message)  # what would be valid
            self.assertIsInstance(raised.exception, ValueError)
            # Word for word what `hydrosteer check` prints for the same file.
            run = cli("check", "--config", path, check=False)
            self.assertEqual(run.returncode, 2)
            self.assertIn(f"error: {message}", run.stderr)

    def test_dict_is_validated_like_a_file(self):
        path = SCENARIOS / "paper_4_2_1_no_disturbance.toml"
        document = tomllib.loads(path.read_text())
        from_dict = hydrosteer.load(document)
        from_file = hydrosteer.load(path)
        self.assertEqual(from_dict.to_toml(), from_file.to_toml())
        document["plant"]["load"]["mas_kg"] = 1.0
        with self.assertRaises(hydrosteer.InputError) as from_dict_error:
            hydrosteer.load(document)
        with scratch() as tmp:
            path = pathlib.Path(tmp) / "bad.toml"
            path.write_text("[plant.load]\nmas_kg = 1.0\n")
            with self.assertRaises(hydrosteer.InputError) as from_file_error:
                hydrosteer.load(path)
        self.assertTrue(str(from_dict_error.exception).startswith("<dict>:"))
        # The same message after the position.
        self.assertEqual(POSITION.sub("", str(from_dict_error.exception)),
                         POSITION.sub("", str(from_file_error.exception)))

    def test_overrides_replace_one_key_and_are_validated(self):
        base = hydrosteer.load("nominal")
        heavy = hydrosteer.load("nominal", overrides={"plant.load.mass_kg": 120})
        self.assertIn("mass_kg = 120", heavy.to_toml())
        self.assertNotEqual(base.to_toml(), heavy.to_toml())
        # Only that key changed (the key = value lines; the comments also mark and list it).
        def settings(text):
            return [line.split("  # default: ")[0] for line in text.splitlines()
                    if line and not line.startswith("#")]
        changed = [(a, b) for a, b in zip(settings(base.to_toml()),
                                          settings(heavy.to_toml())) if a != b]
        self.assertEqual(len(changed), 1, changed)
        with self.assertRaises(hydrosteer.InputError) as raised:
            hydrosteer.load("nominal", overrides={"plant.load.mass_kg": -1.0})
        self.assertIn("plant.load.mass_kg", str(raised.exception))
        with self.assertRaises(hydrosteer.InputError) as raised:
            hydrosteer.load("nominal", overrides={"plant.load.mas_kg": 1.0})
        self.assertIn("mas_kg", str(raised.exception))


if __name__ == "__main__":
    unittest.main()
