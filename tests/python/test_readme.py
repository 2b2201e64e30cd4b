"""The README's Python example is a program that prints what the README shows."""
import os
import re
import subprocess
import sys
import unittest

from support import SOURCE_DIR


class ReadmeTest(unittest.TestCase):
    def test_the_readme_example_prints_its_output(self):
        readme = (SOURCE_DIR / "README.md").read_text()
        section = readme.split("## Use it from Python", 1)[1].split("\n## ", 1)[0]
        program, shown = re.search(r"```python\n(.*?)```\s*```text\n(.*?)```", section,
                                   re.S).groups()
        command, expected = shown.split("\n", 1)
        self.assertTrue(command.startswith("$ PYTHONPATH=build/python /usr/bin/python3"))
        run = subprocess.run([sys.executable, "-c", program], cwd=SOURCE_DIR, env=os.environ,
                             capture_output=True, text=True, timeout=60, check=True)
        self.assertEqual(run.stdout, expected)


if __name__ == "__main__":
    unittest.main()
