// A built-in function called with the wrong number of arguments is reported at the call.

model_dsl::model! {
    pub model Pendulum {
        params { g, l }
        states { phi, omega }

        der(phi) == omega;
        l * der(omega) == -g * sin(phi, 2);
    }
}

fn main() {}
