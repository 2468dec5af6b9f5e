// What the harnesses share: an AI built from its class name, "--key value" options, and the
// server loop of the harnesses that answer one command per line (Bench, CoacGames, DigestGames,
// SearchBench). Compiled with every harness (benchmarks/javaref.py).
import ai.core.AI;
import java.io.BufferedReader;
import java.io.InputStreamReader;
import java.lang.reflect.Constructor;
import java.util.Arrays;
import java.util.HashMap;
import java.util.Map;
import rts.units.UnitTypeTable;

public final class Harness {
    private Harness() {}

    /** One command of a server: the words of its line (the command's name first) in, one JSON line out. */
    interface Command {
        String answer(String[] words) throws Exception;
    }

    /** An AI of class CLS, built with its (UnitTypeTable) constructor, or with no arguments. */
    static AI build(String cls, UnitTypeTable utt) throws Exception {
        Class<?> c = Class.forName(cls);
        try {
            Constructor<?> k = c.getConstructor(UnitTypeTable.class);
            return (AI) k.newInstance(utt);
        } catch (NoSuchMethodException e) {
            return (AI) c.getConstructor().newInstance();
        }
    }

    /** "--key value" pairs of ARGS, each key one of KNOWN (else IllegalArgumentException "unknown option"). */
    static Map<String, String> options(String[] args, String... known) {
        Map<String, String> out = new HashMap<>();
        for (int i = 0; i < args.length; i += 2) {
            String k = args[i], v = args[i + 1];
            if (!Arrays.asList(known).contains(k)) throw new IllegalArgumentException("unknown option " + k);
            out.put(k, v);
        }
        return out;
    }

    static int option(Map<String, String> options, String key, int otherwise) {
        String v = options.get(key);
        return v == null ? otherwise : Integer.parseInt(v);
    }

    /**
     * Answer one command per line of stdin with one JSON line on stdout until "quit" or the end of
     * stdin; blank lines are skipped. A command not in COMMANDS, or one that throws, is answered
     * {"error":"..."} (errors of the JVM too, such as a bot's missing class) and the server goes on.
     */
    static void serve(Map<String, Command> commands) throws Exception {
        BufferedReader in = new BufferedReader(new InputStreamReader(System.in));
        String line;
        while ((line = in.readLine()) != null) {
            String[] w = line.trim().split("\\s+");
            if (w.length == 0 || w[0].isEmpty()) continue;
            if (w[0].equals("quit")) break;
            String out;
            try {
                Command c = commands.get(w[0]);
                out = c != null ? c.answer(w) : "{\"error\":\"unknown command " + w[0] + "\"}";
            } catch (Throwable e) {
                out = "{\"error\":\"" + e.toString().replace("\\", "\\\\").replace("\"", "'") + "\"}";
            }
            System.out.println(out);
            System.out.flush();
        }
    }
}
